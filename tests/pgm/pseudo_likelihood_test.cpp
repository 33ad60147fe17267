#include "pgm/pseudo_likelihood.hpp"

#include <cmath>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "crf_test_util.hpp"
#include "pgm/crf_graph.hpp"

namespace pgm {
namespace {

using testing::random_graph;
using testing::randomize_weights;
using testing::small_model;

std::vector<LabelledCrfGraph> random_dataset(const CrfModel& model, int count, bool confidence, std::mt19937& rng) {
  std::vector<LabelledCrfGraph> out;
  for (int g = 0; g < count; ++g)
    out.push_back(random_graph(model, 2 + g % 5, 0.5, confidence, rng, "s" + std::to_string(g % 3)));
  return out;
}

// The pseudo-likelihood computed from the instantiated factor graph: for
// every node, the conditional of its true label with all other nodes at
// their true labels, by re-scoring the whole graph per candidate label.
double reference_objective(const CrfModel& model, const std::vector<LabelledCrfGraph>& data,
                           const PseudoLikelihoodOptions& o) {
  double total = 0.0;
  for (const LabelledCrfGraph& g : data) {
    const FactorGraph fg = instantiate(model, g.graph);
    for (int i = 0; i < fg.num_variables(); ++i) {
      Assignment a = g.labels;
      std::vector<double> s;
      for (int l = 0; l < fg.cardinality(i); ++l) {
        a[static_cast<std::size_t>(i)] = l;
        s.push_back(fg.log_score(a));
      }
      double mx = -INFINITY;
      for (double x : s) mx = std::max(mx, x);
      double z = 0.0;
      for (double x : s) z += std::exp(x - mx);
      const int y = g.labels[static_cast<std::size_t>(i)];
      const double cw = o.class_weights.empty() ? 1.0 : o.class_weights[0][static_cast<std::size_t>(y)];
      total += cw * (mx + std::log(z) - s[static_cast<std::size_t>(y)]);
    }
  }
  total /= static_cast<double>(data.size());
  double sn = 0.0;
  double se = 0.0;
  const auto w = model.parameters();
  for (int k = 0; k < model.num_parameters(); ++k)
    (k < model.num_node_parameters() ? sn : se) += w[static_cast<std::size_t>(k)] * w[static_cast<std::size_t>(k)];
  return total + 0.5 * o.l2_node * sn + 0.5 * o.l2_edge * se;
}

using Case = std::tuple<UnaryMode, TieKind, bool /*l2*/, bool /*class weights*/>;

class PseudoLikelihoodGradient : public ::testing::TestWithParam<Case> {};

TEST_P(PseudoLikelihoodGradient, MatchesFiniteDifferencesAndTheFactorGraph) {
  const auto [mode, tie, l2, class_weights] = GetParam();
  std::mt19937 rng(1234 + static_cast<int>(mode) * 7 + static_cast<int>(tie) * 3);
  CrfModel model = small_model(3, 2, 2, mode, tie);
  randomize_weights(model, rng, 0.7);
  // A non-trivial standardisation, so its handling is covered too.
  model.set_node_standardization(0, Standardization{{0.5, -1.0}, {2.0, 0.5}});
  model.set_edge_standardization(0, Standardization{{0.1, 0.2}, {1.5, 3.0}});
  const auto data = random_dataset(model, 12, mode != UnaryMode::kLinear, rng);

  PseudoLikelihoodOptions o;
  o.l2_node = l2 ? 0.3 : 0.0;
  o.l2_edge = l2 ? 0.7 : 0.0;
  if (class_weights) o.class_weights = {{0.5, 2.0, 1.25}};
  o.num_threads = 1;
  const PseudoLikelihood pl(model, data, o);
  ASSERT_EQ(pl.num_parameters(), model.num_parameters());

  std::vector<double> w(model.parameters().begin(), model.parameters().end());
  std::vector<double> grad(w.size());
  const double value = pl.evaluate(w, grad);
  EXPECT_TRUE(std::isfinite(value));
  EXPECT_NEAR(value, reference_objective(model, data, o), 1e-10 * std::max(1.0, std::abs(value)));
  EXPECT_EQ(pl.evaluate(w), value);

  const double h = 1e-6;
  for (std::size_t k = 0; k < w.size(); ++k) {
    std::vector<double> wp = w;
    std::vector<double> wm = w;
    wp[k] += h;
    wm[k] -= h;
    const double fd = (pl.evaluate(wp) - pl.evaluate(wm)) / (2 * h);
    EXPECT_NEAR(grad[k], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "weight " << k;
  }
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  const auto [mode, tie, l2, cw] = info.param;
  return to_string(mode) + "_" + to_string(tie) + (l2 ? "_l2" : "_nol2") + (cw ? "_classweights" : "");
}

INSTANTIATE_TEST_SUITE_P(EveryUnaryModeAndTie, PseudoLikelihoodGradient,
                         ::testing::Combine(::testing::Values(UnaryMode::kLinear, UnaryMode::kConfidenceScaled,
                                                              UnaryMode::kConfidencePrior,
                                                              UnaryMode::kConfidenceFeatures),
                                            ::testing::Values(TieKind::kFull, TieKind::kSymmetric, TieKind::kTranspose,
                                                              TieKind::kDiagonal, TieKind::kPotts),
                                            ::testing::Bool(), ::testing::Bool()),
                         case_name);

TEST(PseudoLikelihood, GradientIsRightWithTwoNodeTypesOfDifferentClassCounts) {
  NodeType a{"table_item", {"mug", "plate"}, {"size"}, true, UnaryMode::kConfidenceScaled, 1e-6};
  NodeType b{"tool", {"pen", "knife", "spoon"}, {"size", "length"}, false, UnaryMode::kLinear, 1e-6};
  EdgeType ab{"ab", 0, 1, {"dist"}, true, {}};
  EdgeType bb{
      "bb", 1, 1, {"dist", "angle"}, false, {WeightTie{TieKind::kSymmetric, -1}, WeightTie{TieKind::kFull, -1}}};
  CrfModel model({a, b}, {ab, bb});
  std::mt19937 rng(5);
  randomize_weights(model, rng);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<LabelledCrfGraph> data;
  for (int g = 0; g < 6; ++g) {
    LabelledCrfGraph lg;
    lg.graph.nodes = {{0, {n(rng)}, {0.3, 0.7}}, {1, {n(rng), n(rng)}, {}}, {1, {n(rng), n(rng)}, {}}};
    lg.graph.edges = {{0, 1, 0, {n(rng)}}, {0, 2, 0, {n(rng)}}, {2, 1, 1, {n(rng), n(rng)}}};
    lg.labels = {g % 2, g % 3, (g + 1) % 3};
    data.push_back(lg);
  }
  PseudoLikelihoodOptions o;
  o.l2_node = 0.1;
  o.l2_edge = 0.2;
  o.class_weights = {{1.0, 3.0}, {0.5, 1.0, 2.0}};
  const PseudoLikelihood pl(model, data, o);
  std::vector<double> w(model.parameters().begin(), model.parameters().end());
  std::vector<double> grad(w.size());
  pl.evaluate(w, grad);
  const double h = 1e-6;
  for (std::size_t k = 0; k < w.size(); ++k) {
    std::vector<double> wp = w;
    std::vector<double> wm = w;
    wp[k] += h;
    wm[k] -= h;
    const double fd = (pl.evaluate(wp) - pl.evaluate(wm)) / (2 * h);
    EXPECT_NEAR(grad[k], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "weight " << k;
  }
}

TEST(PseudoLikelihood, ResultIsBitIdenticalForOneAndManyThreads) {
  std::mt19937 rng(77);
  CrfModel model = small_model(4, 3, 2, UnaryMode::kConfidenceScaled, TieKind::kSymmetric);
  randomize_weights(model, rng);
  const auto data = random_dataset(model, 150, true, rng);
  std::vector<double> w(model.parameters().begin(), model.parameters().end());
  PseudoLikelihoodOptions o1;
  o1.num_threads = 1;
  PseudoLikelihoodOptions o3 = o1;
  o3.num_threads = 3;
  std::vector<double> g1(w.size());
  std::vector<double> g3(w.size());
  const double v1 = PseudoLikelihood(model, data, o1).evaluate(w, g1);
  const double v3 = PseudoLikelihood(model, data, o3).evaluate(w, g3);
  EXPECT_EQ(v1, v3);
  EXPECT_EQ(g1, g3);
}

TEST(PseudoLikelihood, ZeroConfidenceUnderThePriorModeStaysFinite) {
  CrfModel model = small_model(3, 1, 1, UnaryMode::kConfidencePrior, TieKind::kFull);
  LabelledCrfGraph g;
  g.graph.nodes = {{0, {1.0}, {0.0, 0.0, 1.0}}, {0, {2.0}, {0.5, 0.5, 0.0}}};
  g.graph.edges = {{0, 1, 0, {0.3}}};
  g.labels = {0, 2};  // both true labels have zero confidence
  const PseudoLikelihood pl(model, std::vector<LabelledCrfGraph>{g});
  std::vector<double> w(static_cast<std::size_t>(model.num_parameters()), 0.1);
  std::vector<double> grad(w.size());
  const double v = pl.evaluate(w, grad);
  EXPECT_TRUE(std::isfinite(v));
  for (double x : grad) EXPECT_TRUE(std::isfinite(x));
}

TEST(PseudoLikelihood, RejectsBadOptionsAndGraphs) {
  CrfModel model = small_model(2, 1, 1, UnaryMode::kLinear, TieKind::kFull);
  std::mt19937 rng(3);
  auto data = random_dataset(model, 3, false, rng);
  PseudoLikelihoodOptions bad;
  bad.l2_node = -1.0;
  EXPECT_THROW(PseudoLikelihood(model, data, bad), OptionsError);
  PseudoLikelihoodOptions cw;
  cw.class_weights = {{1.0}};
  EXPECT_THROW(PseudoLikelihood(model, data, cw), OptionsError);
  EXPECT_THROW(PseudoLikelihood(model, std::vector<LabelledCrfGraph>{}), ModelError);
  data[1].labels[0] = 5;
  try {
    PseudoLikelihood pl(model, data);
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("training graph 1"), std::string::npos) << e.what();
  }
}

TEST(PseudoLikelihood, InverseFrequencyClassWeightsBalanceTheClasses) {
  CrfModel model = small_model(3, 0, 0, UnaryMode::kLinear, TieKind::kFull);
  LabelledCrfGraph g;
  g.graph.nodes.assign(4, CrfNode{0, {}, {}});
  g.labels = {0, 0, 0, 1};
  const auto w = inverse_frequency_class_weights(model, std::vector<LabelledCrfGraph>{g});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_DOUBLE_EQ(w[0][0], 4.0 / 9.0);
  EXPECT_DOUBLE_EQ(w[0][1], 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(w[0][2], 1.0);
}

}  // namespace
}  // namespace pgm
