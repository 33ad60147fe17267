#include "features/similarity_features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace features {
namespace {

OrientedBox box(double x, double y, double z, double dx, double dy, double dz) {
  OrientedBox b;
  b.center = {x, y, z};
  b.size = {dx, dy, dz};
  return b;
}

struct Pair {
  OrientedBox b1 = box(0.0, 0.0, 0.0, 0.4, 0.3, 0.2);
  OrientedBox b2 = box(0.3, 0.4, 1.2, 0.2, 0.2, 0.5);
  Eigen::Vector3d c1{0.7, 0.2, 0.1};
  Eigen::Vector3d c2{0.1, 0.6, 0.3};
};

const std::vector<std::string> kCats{"mug", "book", "pen"};

TEST(SimilarityFeatures, SetsParseAndPrint) {
  for (auto s : {SimilarityFeatureSet::kA, SimilarityFeatureSet::kB, SimilarityFeatureSet::kC, SimilarityFeatureSet::kD,
                 SimilarityFeatureSet::kAll}) {
    EXPECT_EQ(parse_similarity_feature_set(to_string(s)), s);
  }
  EXPECT_EQ(to_string(SimilarityFeatureSet::kAll), "all");
  EXPECT_EQ(parse_similarity_feature_set("(C)"), SimilarityFeatureSet::kC);
  EXPECT_EQ(parse_similarity_feature_set(" All "), SimilarityFeatureSet::kAll);
  EXPECT_THROW(parse_similarity_feature_set("e"), std::invalid_argument);
  try {
    parse_similarity_feature_set("(E)");
    ADD_FAILURE() << "(E) was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown similarity feature set '(E)' (expected one of: a, b, c, d, all)");
  }
}

TEST(SimilarityFeatures, NamesOfTheFourSetsOfSection531) {
  using V = std::vector<std::string>;
  EXPECT_EQ(similarity_feature_names(SimilarityFeatureSet::kA, kCats), (V{"distance", "diff_object_types_norm"}));
  EXPECT_EQ(similarity_feature_names(SimilarityFeatureSet::kB, kCats),
            (V{"distance", "diff_object_types_mug", "diff_object_types_book", "diff_object_types_pen"}));
  EXPECT_EQ(similarity_feature_names(SimilarityFeatureSet::kC, kCats),
            (V{"distance", "diff_object_types_norm", "diff_h_area", "diff_h_elong", "diff_v_area", "diff_v_elong",
               "volume_ratio"}));
  EXPECT_EQ(similarity_feature_names(SimilarityFeatureSet::kD, kCats).size(), 9u);
  EXPECT_EQ(similarity_feature_names(SimilarityFeatureSet::kAll, kCats).size(), 10u);
  for (auto s : {SimilarityFeatureSet::kA, SimilarityFeatureSet::kB, SimilarityFeatureSet::kC, SimilarityFeatureSet::kD,
                 SimilarityFeatureSet::kAll}) {
    EXPECT_EQ(static_cast<int>(similarity_feature_names(s, kCats).size()), similarity_feature_count(s, 3));
  }
}

TEST(SimilarityFeatures, HandComputedValuesOfTable1) {
  const Pair p;
  const Eigen::VectorXd f = similarity_features(SimilarityFeatureSet::kAll, {p.b1, p.c1}, {p.b2, p.c2});
  ASSERT_EQ(f.size(), 10);
  EXPECT_NEAR(f[0], 1.3, 1e-12);              // sqrt(0.09 + 0.16 + 1.44)
  EXPECT_NEAR(f[1], std::sqrt(0.56), 1e-12);  // |(0.6, -0.4, -0.2)|
  EXPECT_NEAR(f[2], 0.36, 1e-12);
  EXPECT_NEAR(f[3], 0.16, 1e-12);
  EXPECT_NEAR(f[4], 0.04, 1e-12);
  EXPECT_NEAR(f[5], (0.12 - 0.04) * (0.12 - 0.04), 1e-12);  // diff_h_area
  EXPECT_NEAR(f[6], 1.0 / 9.0, 1e-12);                      // diff_h_elong
  const double av2 = 0.5 * std::sqrt(0.08);
  EXPECT_NEAR(f[7], (0.1 - av2) * (0.1 - av2), 1e-12);  // diff_v_area
  const double ev2 = 0.5 / std::sqrt(0.08);
  EXPECT_NEAR(f[8], (0.4 - ev2) * (0.4 - ev2), 1e-12);  // diff_v_elong
  EXPECT_NEAR(f[9], 1.2, 1e-12);                        // volume_ratio
}

TEST(SimilarityFeatures, SubsetsAreTheMatchingEntriesOfTheFullSet) {
  const Pair p;
  const Eigen::VectorXd all = similarity_features(SimilarityFeatureSet::kAll, {p.b1, p.c1}, {p.b2, p.c2});
  const auto names_all = similarity_feature_names(SimilarityFeatureSet::kAll, kCats);
  for (auto s :
       {SimilarityFeatureSet::kA, SimilarityFeatureSet::kB, SimilarityFeatureSet::kC, SimilarityFeatureSet::kD}) {
    const Eigen::VectorXd f = similarity_features(s, {p.b1, p.c1}, {p.b2, p.c2});
    const auto names = similarity_feature_names(s, kCats);
    ASSERT_EQ(static_cast<std::size_t>(f.size()), names.size());
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto it = std::find(names_all.begin(), names_all.end(), names[i]);
      ASSERT_NE(it, names_all.end());
      EXPECT_EQ(f[static_cast<Eigen::Index>(i)], all[it - names_all.begin()]) << names[i];
    }
  }
}

TEST(SimilarityFeatures, SymmetricExceptTheVolumeRatio) {
  const Pair p;
  const Eigen::VectorXd f = similarity_features(SimilarityFeatureSet::kAll, {p.b1, p.c1}, {p.b2, p.c2});
  const Eigen::VectorXd g = similarity_features(SimilarityFeatureSet::kAll, {p.b2, p.c2}, {p.b1, p.c1});
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(f[i], g[i], 1e-12);
  EXPECT_NEAR(g[9], 1.0 / f[9], 1e-12);
}

TEST(SimilarityFeatures, WrongSizesThrow) {
  const Pair p;
  const Eigen::Vector2d short_c(0.5, 0.5);
  EXPECT_THROW(similarity_features(SimilarityFeatureSet::kA, {p.b1, p.c1}, {p.b2, short_c}), std::invalid_argument);
  std::vector<double> out(3);
  EXPECT_THROW(similarity_features(SimilarityFeatureSet::kA, {p.b1, p.c1}, {p.b2, p.c2}, out), std::invalid_argument);
}

TEST(SimilarityFeatures, DegenerateInputIsFinite) {
  const OrientedBox empty = box(0, 0, 0, 0, 0, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const OrientedBox bad = box(nan, 0, 0, nan, 0, 0);
  const Eigen::Vector3d c(0.3, 0.3, 0.4);
  const Eigen::Vector3d cn(nan, 0.3, 0.4);
  const Eigen::VectorXd f = similarity_features(SimilarityFeatureSet::kAll, {empty, c}, {empty, c});
  EXPECT_TRUE(f.allFinite());
  EXPECT_EQ(f[0], 0.0);
  EXPECT_EQ(f[9], 1.0);  // both volumes floored
  EXPECT_TRUE(similarity_features(SimilarityFeatureSet::kAll, {bad, cn}, {empty, c}).allFinite());
  // No categories at all.
  const Eigen::VectorXd none(0);
  EXPECT_EQ(similarity_features(SimilarityFeatureSet::kD, {empty, none}, {empty, none}).size(), 6);
}

}  // namespace
}  // namespace features
