#include "anchoring/similarity.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace anchoring {
namespace {

using features::SimilarityFeatureSet;

// Feature set (a): distance and |c1 - c2|. Same pairs lie near the origin,
// different ones far from it, with a little overlap.
std::vector<SimilaritySample> synthetic_samples(unsigned seed, int same, int different) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<SimilaritySample> out;
  for (int i = 0; i < same; ++i) {
    out.push_back({{std::abs(0.05 + 0.04 * noise(rng)), std::abs(0.1 + 0.08 * noise(rng))}, true, "s"});
  }
  for (int i = 0; i < different; ++i) {
    out.push_back({{std::abs(0.5 + 0.2 * noise(rng)), std::abs(0.8 + 0.3 * noise(rng))}, false, "s"});
  }
  return out;
}

TEST(Similarity, NegativeMeansSameObject) {
  const auto samples = synthetic_samples(1, 200, 600);
  const SimilarityModel m = SimilarityModel::train(samples, 9);
  ASSERT_TRUE(m.trained());
  EXPECT_LT(m.similarity(std::vector<double>{0.02, 0.05}), 0.0);
  EXPECT_GT(m.similarity(std::vector<double>{0.8, 1.0}), 0.0);
  // Farther and more different means less similar.
  EXPECT_LT(m.similarity(std::vector<double>{0.1, 0.2}), m.similarity(std::vector<double>{0.3, 0.2}));
  const SimilarityReport r = m.evaluate(samples);
  EXPECT_GT(r.accuracy(), 0.97);
  EXPECT_EQ(r.same_total, 200);
  EXPECT_EQ(r.different_total, 600);
}

TEST(Similarity, SignDoesNotDependOnWhichLabelLiblinearSawFirst) {
  auto samples = synthetic_samples(2, 100, 300);
  const SimilarityModel same_first = SimilarityModel::train(samples, 9);
  std::reverse(samples.begin(), samples.end());
  const SimilarityModel different_first = SimilarityModel::train(samples, 9);
  for (double d : {0.0, 0.1, 0.3, 0.6}) {
    const std::vector<double> f{d, d};
    EXPECT_NEAR(same_first.similarity(f), different_first.similarity(f), 1e-3);
  }
}

TEST(Similarity, IsTheSignedDistanceInHesseNormalForm) {
  const SimilarityModel m = SimilarityModel::train(synthetic_samples(3, 100, 300), 9);
  double norm2 = 0.0;
  for (double w : m.normal()) norm2 += w * w;
  EXPECT_NEAR(norm2, 1.0, 1e-12);
  // Moving by t along the normal in standardised space changes s by t.
  const std::vector<double> f{0.2, 0.3};
  std::vector<double> g = f;
  const double t = 0.25;
  for (std::size_t k = 0; k < g.size(); ++k) g[k] += t * m.normal()[k] * m.scale()[k];
  EXPECT_NEAR(m.similarity(g) - m.similarity(f), t, 1e-12);
}

TEST(Similarity, ComputesTable1FeaturesOfAnObjectAndAnAnchor) {
  const SimilarityModel m = SimilarityModel::train(synthetic_samples(4, 100, 300), 3);
  features::OrientedBox b1, b2;
  b1.center = {1.0, 0.0, 0.8};
  b1.size = {0.1, 0.1, 0.1};
  b2 = b1;
  b2.center.x() += 0.3;
  const Eigen::Vector3d c1(0.8, 0.1, 0.1), c2(0.1, 0.8, 0.1);
  const double s = m.similarity(features::SimilarityObject{b1, c1}, features::SimilarityObject{b2, c2});
  EXPECT_NEAR(s, m.similarity(std::vector<double>{0.3, (c1 - c2).norm()}), 1e-12);
}

TEST(Similarity, RoundTripsThroughJson) {
  SimilarityTrainingOptions options;
  options.balance_classes = true;
  options.loss = SvmLoss::kL1LossDual;
  const SimilarityModel m = SimilarityModel::train(synthetic_samples(5, 50, 300), 9, options);
  const SimilarityModel back = SimilarityModel::from_json(nlohmann::json::parse(m.to_json().dump()));
  EXPECT_EQ(back.normal(), m.normal());
  EXPECT_EQ(back.mean(), m.mean());
  EXPECT_EQ(back.scale(), m.scale());
  EXPECT_EQ(back.offset(), m.offset());
  EXPECT_EQ(back.feature_set(), SimilarityFeatureSet::kA);
}

TEST(Similarity, BalancingClassesRaisesSameObjectRecall) {
  const auto samples = synthetic_samples(6, 30, 900);
  SimilarityTrainingOptions balanced;
  balanced.balance_classes = true;
  const auto plain = SimilarityModel::train(samples, 9).evaluate(samples);
  const auto weighted = SimilarityModel::train(samples, 9, balanced).evaluate(samples);
  EXPECT_GE(weighted.recall_same(), plain.recall_same());
}

TEST(Similarity, RejectsBadInputWithAMessage) {
  auto one_class = synthetic_samples(7, 0, 10);
  EXPECT_THROW(SimilarityModel::train(one_class, 9), std::invalid_argument);
  auto wrong_size = synthetic_samples(7, 5, 5);
  wrong_size[3].features.push_back(1.0);
  EXPECT_THROW(SimilarityModel::train(wrong_size, 9), std::invalid_argument);
  nlohmann::json j = SimilarityModel::train(synthetic_samples(8, 20, 20), 9).to_json();
  j["scale"][0] = -1.0;
  EXPECT_THROW(SimilarityModel::from_json(j), SimilarityFormatError);
  j.erase("normal");
  try {
    SimilarityModel::from_json(j, "model.similarity");
    FAIL();
  } catch (const SimilarityFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("model.similarity.normal"), std::string::npos);
  }
}

// Every pair at least distance_bound(t) apart has s >= t, for each feature
// set, at thresholds around the pairs' similarities; a model with a negative
// weight on another feature, or none on the distance, gives no bound.
TEST(Similarity, DistanceBoundHoldsForEveryPairBeyondIt) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0), weight(0.05, 1.0);
  const int k = 4;
  for (auto set : {SimilarityFeatureSet::kA, SimilarityFeatureSet::kB, SimilarityFeatureSet::kC,
                   SimilarityFeatureSet::kD, SimilarityFeatureSet::kAll}) {
    const auto n = static_cast<std::size_t>(features::similarity_feature_count(set, k));
    std::vector<double> mean(n), scale(n), normal(n);
    for (std::size_t f = 0; f < n; ++f) {
      mean[f] = u(rng);
      scale[f] = 0.1 + u(rng);
      normal[f] = weight(rng);
    }
    const SimilarityModel m(set, k, mean, scale, normal, u(rng) - 0.5);
    int beyond = 0;
    for (double t : {-1.0, -0.2, 0.0, 0.3, 2.0}) {
      const double d0 = m.distance_bound(t);
      ASSERT_TRUE(std::isfinite(d0)) << features::to_string(set);
      for (int trial = 0; trial < 400; ++trial) {
        features::OrientedBox a, b;
        a.center = {u(rng), u(rng), u(rng)};
        a.size = {0.05 + 0.1 * u(rng), 0.05 + 0.1 * u(rng), 0.05 + 0.1 * u(rng)};
        a.yaw = u(rng);
        b = a;
        // Pairs from well inside to beyond the bound, some exactly at it.
        const double d = trial % 10 == 0 ? d0 : 3.0 * d0 * u(rng) + 0.01 * u(rng);
        const Eigen::Vector3d dir = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
        b.center = a.center + d * dir;
        b.size.x() *= 0.5 + u(rng);
        Eigen::VectorXd ca(k), cb(k);
        for (int c = 0; c < k; ++c) {
          ca[c] = u(rng);
          cb[c] = trial % 3 == 0 ? ca[c] : u(rng);
        }
        const features::SimilarityObject x{b, cb}, y{a, ca};
        if ((b.center - a.center).norm() < d0) continue;
        ++beyond;
        EXPECT_GE(m.similarity(x, y), t) << features::to_string(set) << " t " << t << " d " << d;
      }
    }
    EXPECT_GT(beyond, 500);
  }
  // No bound without a positive weight on the distance, or with a negative
  // weight on another feature.
  EXPECT_EQ(SimilarityModel(SimilarityFeatureSet::kA, 9, {0.4, 0.6}, {0.3, 0.3}, {-0.9, 0.4}, 1.0).distance_bound(0.0),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(SimilarityModel(SimilarityFeatureSet::kA, 9, {0.4, 0.6}, {0.3, 0.3}, {0.9, -0.4}, 1.0).distance_bound(0.0),
            std::numeric_limits<double>::infinity());
  // The demo model's: pairs 0.26 m apart or more are "different".
  const SimilarityModel demo(SimilarityFeatureSet::kA, 9, {0.4238697492835393, 0.6643447735061425},
                             {0.30821711996603796, 0.3186913344723385}, {0.9650479923165577, 0.26207321977985665},
                             1.0610593559688857);
  EXPECT_NEAR(demo.distance_bound(0.0), 0.2595, 1e-3);
}

}  // namespace
}  // namespace anchoring
