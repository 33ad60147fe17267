#include "pgm/training_objective.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "crf_test_util.hpp"
#include "pgm/crf_graph.hpp"
#include "pgm/crf_trainer.hpp"
#include "pgm/loopy_bp.hpp"

namespace pgm {
namespace {

using testing::enumerate;
using testing::exact_map;
using testing::exact_sample;
using testing::map_accuracy;
using testing::random_graph;
using testing::randomize_weights;
using testing::small_model;

constexpr TieKind kTies[] = {TieKind::kFull, TieKind::kSymmetric, TieKind::kTranspose, TieKind::kDiagonal,
                             TieKind::kPotts};

std::vector<LabelledCrfGraph> random_dataset(const CrfModel& model, int count, bool confidence, std::mt19937& rng) {
  std::vector<LabelledCrfGraph> out;
  for (int g = 0; g < count; ++g)
    out.push_back(random_graph(model, 2 + g % 5, 0.6, confidence, rng, "s" + std::to_string(g % 3)));
  return out;
}

// A random tree (or, with `forest`, a forest) of `n` nodes: node i > 0 joins
// a random earlier node, in a random direction.
LabelledCrfGraph random_tree(const CrfModel& model, int n, bool confidence, bool forest, std::mt19937& rng) {
  LabelledCrfGraph g = random_graph(model, n, 0.0, confidence, rng, "tree");
  std::normal_distribution<double> feat(1.0, 2.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 1; i < n; ++i) {
    if (forest && u(rng) < 0.25) continue;
    const int j = static_cast<int>(u(rng) * i) % i;
    CrfEdge e;
    const bool flip = u(rng) < 0.5;
    e.first = flip ? j : i;
    e.second = flip ? i : j;
    for (std::size_t f = 0; f < model.edge_type(0).features.size(); ++f) e.features.push_back(feat(rng));
    g.graph.edges.push_back(e);
  }
  return g;
}

double l2_term(const CrfModel& model, std::span<const double> w, const ObjectiveOptions& o) {
  double sn = 0.0;
  double se = 0.0;
  for (int k = 0; k < model.num_parameters(); ++k)
    (k < model.num_node_parameters() ? sn : se) += w[static_cast<std::size_t>(k)] * w[static_cast<std::size_t>(k)];
  return 0.5 * o.l2_node * sn + 0.5 * o.l2_edge * se;
}

// -(1/G) sum_g log P(y*_g | x_g) + L2, every assignment enumerated on the
// instantiated factor graph.
double brute_force_likelihood(const CrfModel& model, const std::vector<LabelledCrfGraph>& data,
                              const ObjectiveOptions& o) {
  double total = 0.0;
  for (const LabelledCrfGraph& g : data) {
    const FactorGraph fg = instantiate(model, g.graph);
    std::vector<double> s;
    enumerate(fg, [&](const Assignment&, double score) { s.push_back(score); });
    const double mx = *std::max_element(s.begin(), s.end());
    double z = 0.0;
    for (double x : s) z += std::exp(x - mx);
    total += mx + std::log(z) - fg.log_score(g.labels);
  }
  return total / static_cast<double>(data.size()) + l2_term(model, model.parameters(), o);
}

double hamming(const LabelledCrfGraph& g, const Assignment& a, const ObjectiveOptions& o) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != g.labels[i])
      d += o.class_weights.empty() ? 1.0 : o.class_weights[0][static_cast<std::size_t>(g.labels[i])];
  return d;
}

// (1/G) sum_g max_y [Delta(y, y*) + s(y) - s(y*)] + L2 by enumeration; `gap`
// receives the smallest difference between the best and the second best
// loss-augmented value over the graphs.
double brute_force_hinge(const CrfModel& model, const std::vector<LabelledCrfGraph>& data, const ObjectiveOptions& o,
                         double* gap = nullptr) {
  double total = 0.0;
  double min_gap = std::numeric_limits<double>::infinity();
  for (const LabelledCrfGraph& g : data) {
    const FactorGraph fg = instantiate(model, g.graph);
    const double truth = fg.log_score(g.labels);
    double best = -std::numeric_limits<double>::infinity();
    double second = best;
    enumerate(fg, [&](const Assignment& a, double score) {
      const double v = hamming(g, a, o) + score - truth;
      if (v > best) {
        second = best;
        best = v;
      } else if (v > second) {
        second = v;
      }
    });
    total += best;
    min_gap = std::min(min_gap, best - second);
  }
  if (gap != nullptr) *gap = min_gap;
  return total / static_cast<double>(data.size()) + l2_term(model, model.parameters(), o);
}

// Central finite differences of every weight against the analytic gradient,
// relative tolerance `tol` (absolute below 1).
void expect_gradient_matches_finite_differences(const TrainingObjective& obj, const std::vector<double>& w,
                                                double tol = 1e-6, double h = 1e-6) {
  std::vector<double> grad(w.size());
  obj.evaluate(w, grad);
  for (std::size_t k = 0; k < w.size(); ++k) {
    std::vector<double> wp = w;
    std::vector<double> wm = w;
    wp[k] += h;
    wm[k] -= h;
    const double fd = (obj.evaluate(wp) - obj.evaluate(wm)) / (2 * h);
    EXPECT_NEAR(grad[k], fd, tol * std::max(1.0, std::abs(fd))) << "weight " << k;
  }
}

// A model with a non-trivial standardisation and random weights.
CrfModel random_model(UnaryMode mode, TieKind tie, std::mt19937& rng, double scale = 0.7) {
  CrfModel model = small_model(3, 2, 2, mode, tie);
  randomize_weights(model, rng, scale);
  model.set_node_standardization(0, Standardization{{0.5, -1.0}, {2.0, 0.5}});
  model.set_edge_standardization(0, Standardization{{0.1, 0.2}, {1.5, 3.0}});
  return model;
}

using Case = std::tuple<UnaryMode, TieKind, bool /*l2*/>;

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  const auto [mode, tie, l2] = info.param;
  return to_string(mode) + "_" + to_string(tie) + (l2 ? "_l2" : "_nol2");
}

class LikelihoodObjective : public ::testing::TestWithParam<Case> {};

TEST_P(LikelihoodObjective, EqualsBruteForceAndItsGradientFiniteDifferences) {
  const auto [mode, tie, l2] = GetParam();
  std::mt19937 rng(4321 + static_cast<int>(mode) * 7 + static_cast<int>(tie) * 3 + (l2 ? 1 : 0));
  const CrfModel model = random_model(mode, tie, rng);
  const auto data = random_dataset(model, 12, mode != UnaryMode::kLinear, rng);
  ObjectiveOptions o;
  o.kind = ObjectiveKind::kLikelihood;
  o.l2_node = l2 ? 0.3 : 0.0;
  o.l2_edge = l2 ? 0.7 : 0.0;
  o.num_threads = 1;
  const auto obj = make_objective(model, data, o);
  ASSERT_EQ(obj->num_parameters(), model.num_parameters());
  ASSERT_EQ(obj->num_graphs(), 12);
  EXPECT_TRUE(obj->smooth());
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  std::vector<double> grad(w.size());
  const double value = obj->evaluate(w, grad);
  EXPECT_NEAR(value, brute_force_likelihood(model, data, o), 1e-10 * std::max(1.0, std::abs(value)));
  EXPECT_EQ(obj->evaluate(w), value);
  expect_gradient_matches_finite_differences(*obj, w);
}

// `kind` (bethe or trw) on trees and forests against the exact likelihood:
// value and gradient equal, and the gradient matches finite differences.
void expect_equals_the_likelihood_on_trees(ObjectiveKind kind, const Case& param, unsigned seed) {
  const auto [mode, tie, l2] = param;
  std::mt19937 rng(seed + static_cast<int>(mode) * 7 + static_cast<int>(tie) * 3 + (l2 ? 1 : 0));
  const CrfModel model = random_model(mode, tie, rng);
  std::vector<LabelledCrfGraph> data;
  for (int g = 0; g < 10; ++g)
    data.push_back(random_tree(model, 1 + g % 7, mode != UnaryMode::kLinear, g % 3 == 2, rng));
  ObjectiveOptions o;
  o.l2_node = l2 ? 0.3 : 0.0;
  o.l2_edge = l2 ? 0.7 : 0.0;
  o.num_threads = 1;
  o.bp_tolerance = 1e-13;
  o.kind = ObjectiveKind::kLikelihood;
  const auto exact = make_objective(model, data, o);
  o.kind = kind;
  const auto approx = make_objective(model, data, o);
  EXPECT_TRUE(approx->smooth());
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  std::vector<double> ge(w.size());
  std::vector<double> ga(w.size());
  const double ve = exact->evaluate(w, ge);
  const double va = approx->evaluate(w, ga);
  EXPECT_NEAR(va, ve, 1e-9 * std::max(1.0, std::abs(ve)));
  for (std::size_t k = 0; k < w.size(); ++k) EXPECT_NEAR(ga[k], ge[k], 1e-9) << "weight " << k;
  expect_gradient_matches_finite_differences(*approx, w);
}

class BetheObjective : public ::testing::TestWithParam<Case> {};

TEST_P(BetheObjective, EqualsTheLikelihoodOnTreesAndItsGradientFiniteDifferences) {
  expect_equals_the_likelihood_on_trees(ObjectiveKind::kBethe, GetParam(), 99);
}

class TrwObjective : public ::testing::TestWithParam<Case> {};

TEST_P(TrwObjective, EqualsTheLikelihoodOnTreesAndItsGradientFiniteDifferences) {
  expect_equals_the_likelihood_on_trees(ObjectiveKind::kTrw, GetParam(), 199);
}

INSTANTIATE_TEST_SUITE_P(EveryUnaryModeAndTie, LikelihoodObjective,
                         ::testing::Combine(::testing::Values(UnaryMode::kLinear, UnaryMode::kConfidenceScaled,
                                                              UnaryMode::kConfidencePrior,
                                                              UnaryMode::kConfidenceFeatures),
                                            ::testing::ValuesIn(kTies), ::testing::Bool()),
                         case_name);
INSTANTIATE_TEST_SUITE_P(EveryUnaryModeAndTie, BetheObjective,
                         ::testing::Combine(::testing::Values(UnaryMode::kLinear, UnaryMode::kConfidenceScaled,
                                                              UnaryMode::kConfidencePrior,
                                                              UnaryMode::kConfidenceFeatures),
                                            ::testing::ValuesIn(kTies), ::testing::Bool()),
                         case_name);
INSTANTIATE_TEST_SUITE_P(EveryUnaryModeAndTie, TrwObjective,
                         ::testing::Combine(::testing::Values(UnaryMode::kLinear, UnaryMode::kConfidenceScaled,
                                                              UnaryMode::kConfidencePrior,
                                                              UnaryMode::kConfidenceFeatures),
                                            ::testing::ValuesIn(kTies), ::testing::Bool()),
                         case_name);

TEST(LikelihoodObjective, GradientIsRightWithTwoNodeTypesOfDifferentClassCounts) {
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
  ObjectiveOptions o;
  o.l2_node = 0.1;
  o.l2_edge = 0.2;
  o.kind = ObjectiveKind::kLikelihood;
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  const auto obj = make_objective(model, data, o);
  EXPECT_NEAR(obj->evaluate(w), brute_force_likelihood(model, data, o), 1e-10);
  expect_gradient_matches_finite_differences(*obj, w);
}

TEST(BetheObjective, IsFiniteAndCloseToTheLikelihoodOnALoopyGraph) {
  // Loopy BP gives the Bethe approximation, not log Z: on weak couplings it is
  // close to the exact value but not equal to it.
  std::mt19937 rng(8);
  const CrfModel model = random_model(UnaryMode::kLinear, TieKind::kFull, rng, 0.3);
  std::vector<LabelledCrfGraph> data;
  for (int g = 0; g < 4; ++g) data.push_back(random_graph(model, 6, 1.0, false, rng));
  ObjectiveOptions o;
  o.kind = ObjectiveKind::kLikelihood;
  const auto exact = make_objective(model, data, o);
  o.kind = ObjectiveKind::kBethe;
  const auto bethe = make_objective(model, data, o);
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  std::vector<double> gb(w.size());
  const double vb = bethe->evaluate(w, gb);
  const double ve = exact->evaluate(w);
  EXPECT_TRUE(std::isfinite(vb));
  for (double x : gb) EXPECT_TRUE(std::isfinite(x));
  EXPECT_NE(vb, ve);
  EXPECT_NEAR(vb, ve, 0.1 * std::abs(ve));
}

TEST(BetheObjective, IsLoopyBpsBetheEstimateWithoutClamping) {
  // The objective runs its own message passing; where the library's LoopyBp
  // converges (weak couplings, undamped) both reach the same fixed point.
  std::mt19937 rng(31);
  const CrfModel model = random_model(UnaryMode::kConfidencePrior, TieKind::kFull, rng, 0.4);
  const std::vector<LabelledCrfGraph> data{random_graph(model, 7, 0.7, true, rng)};
  ObjectiveOptions o;
  o.kind = ObjectiveKind::kBethe;
  o.l2_node = 0.0;
  o.l2_edge = 0.0;
  o.bp_clamped_variables = 0;
  o.bp_tolerance = 1e-12;
  o.bp_max_iterations = 2000;
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  LoopyBpOptions lo;
  lo.semiring = BpSemiring::kSumProduct;
  lo.tolerance = 1e-12;
  lo.max_iterations = 2000;
  const FactorGraph fg = instantiate(model, data[0].graph);
  const MarginalResult r = LoopyBp(lo).solve_marginals(fg);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(make_objective(model, data, o)->evaluate(w), r.log_z.value() - fg.log_score(data[0].labels), 1e-8);
}

// Random loopy graphs of 5 to 7 nodes, one objective per graph (no L2), for
// the per-graph comparisons below.
std::vector<LabelledCrfGraph> loopy_graphs(const CrfModel& model, int count, std::mt19937& rng) {
  std::vector<LabelledCrfGraph> out;
  for (int g = 0; g < count; ++g) out.push_back(random_graph(model, 5 + g % 3, 0.7, true, rng, "loopy"));
  return out;
}

ObjectiveOptions without_l2(ObjectiveKind kind, int clamped) {
  ObjectiveOptions o;
  o.kind = kind;
  o.l2_node = 0.0;
  o.l2_edge = 0.0;
  o.num_threads = 1;
  o.bp_clamped_variables = clamped;
  o.bp_tolerance = 1e-12;
  o.bp_max_iterations = 5000;
  return o;
}

TEST(TrwObjective, IsAnUpperBoundOnTheLikelihoodLossOfEveryLoopyGraph) {
  std::mt19937 rng(41);
  const CrfModel model = random_model(UnaryMode::kConfidenceScaled, TieKind::kFull, rng, 1.5);
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  double looser = 0.0;
  for (const LabelledCrfGraph& g : loopy_graphs(model, 12, rng)) {
    const std::vector<LabelledCrfGraph> one{g};
    const double exact = make_objective(model, one, without_l2(ObjectiveKind::kLikelihood, 0))->evaluate(w);
    const double trw0 = make_objective(model, one, without_l2(ObjectiveKind::kTrw, 0))->evaluate(w);
    const double trw1 = make_objective(model, one, without_l2(ObjectiveKind::kTrw, 1))->evaluate(w);
    EXPECT_GE(trw0, exact - 1e-9);
    EXPECT_GE(trw1, exact - 1e-9);
    looser += trw0 - exact;
  }
  EXPECT_GT(looser, 0.1);  // a bound, not the exact value
}

TEST(TrwObjective, IsConvexAlongRandomSegments) {
  std::mt19937 rng(43);
  const CrfModel model = random_model(UnaryMode::kConfidenceScaled, TieKind::kSymmetric, rng, 1.0);
  const auto data = loopy_graphs(model, 6, rng);
  for (int clamped : {0, 1}) {
    const auto obj = make_objective(model, data, without_l2(ObjectiveKind::kTrw, clamped));
    std::normal_distribution<double> n(0.0, 1.5);
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<double> a(static_cast<std::size_t>(model.num_parameters()));
      std::vector<double> b(a.size());
      std::vector<double> mid(a.size());
      for (std::size_t k = 0; k < a.size(); ++k) {
        a[k] = n(rng);
        b[k] = n(rng);
        mid[k] = 0.5 * (a[k] + b[k]);
      }
      EXPECT_LE(obj->evaluate(mid), 0.5 * (obj->evaluate(a) + obj->evaluate(b)) + 1e-9) << "clamped " << clamped;
    }
  }
}

class ReweightedObjectiveOnLoops : public ::testing::TestWithParam<std::tuple<ObjectiveKind, int /*clamped*/>> {};

TEST_P(ReweightedObjectiveOnLoops, GradientMatchesFiniteDifferences) {
  const auto [kind, clamped] = GetParam();
  std::mt19937 rng(47 + clamped);
  const CrfModel model = random_model(UnaryMode::kConfidenceScaled, TieKind::kFull, rng, 0.5);
  const auto data = loopy_graphs(model, 6, rng);
  ObjectiveOptions o = without_l2(kind, clamped);
  o.l2_node = 0.2;
  const auto obj = make_objective(model, data, o);
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  expect_gradient_matches_finite_differences(*obj, w, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(BetheAndTrw, ReweightedObjectiveOnLoops,
                         ::testing::Combine(::testing::Values(ObjectiveKind::kBethe, ObjectiveKind::kTrw),
                                            ::testing::Values(0, 1, 2)),
                         [](const ::testing::TestParamInfo<std::tuple<ObjectiveKind, int>>& info) {
                           return to_string(std::get<0>(info.param)) + "_clamped" +
                                  std::to_string(std::get<1>(info.param));
                         });

TEST(ReweightedObjectiveOnLoops, IsTheLikelihoodWhenClampingLeavesForests) {
  // Clamping enough variables leaves forests, where BP and TRW are exact.
  std::mt19937 rng(53);
  const CrfModel model = random_model(UnaryMode::kConfidencePrior, TieKind::kTranspose, rng, 1.0);
  const auto data = loopy_graphs(model, 6, rng);
  const auto exact = make_objective(model, data, without_l2(ObjectiveKind::kLikelihood, 0));
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  std::vector<double> ge(w.size());
  const double ve = exact->evaluate(w, ge);
  for (ObjectiveKind kind : {ObjectiveKind::kBethe, ObjectiveKind::kTrw}) {
    const auto approx = make_objective(model, data, without_l2(kind, 7));
    std::vector<double> ga(w.size());
    EXPECT_NEAR(approx->evaluate(w, ga), ve, 1e-9) << to_string(kind);
    for (std::size_t k = 0; k < w.size(); ++k) EXPECT_NEAR(ga[k], ge[k], 1e-9) << to_string(kind) << " weight " << k;
  }
}

TEST(ReweightedObjectiveOnLoops, WarmStartsReachTheColdStartsFixedPoint) {
  // TRW's fixed point is unique, so where BP starts changes nothing beyond
  // the tolerance; without warm starts the objective is a function of w.
  std::mt19937 rng(59);
  const CrfModel model = random_model(UnaryMode::kConfidenceScaled, TieKind::kFull, rng, 0.8);
  const auto data = loopy_graphs(model, 8, rng);
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  std::vector<double> far = w;
  for (double& x : far) x = -2.0 * x + 0.3;
  for (int clamped : {0, 1}) {
    ObjectiveOptions o = without_l2(ObjectiveKind::kTrw, clamped);
    o.bp_tolerance = 1e-11;
    o.bp_warm_start = false;
    const auto cold = make_objective(model, data, o);
    o.bp_warm_start = true;
    const auto warm = make_objective(model, data, o);
    const double reference = cold->evaluate(w);
    warm->evaluate(far);  // leaves its messages at the fixed point of other weights
    EXPECT_NEAR(warm->evaluate(w), reference, 1e-8) << "clamped " << clamped;
    cold->evaluate(far);
    EXPECT_EQ(cold->evaluate(w), reference) << "clamped " << clamped;
  }
}

class MaxMarginObjective : public ::testing::TestWithParam<Case> {};

TEST_P(MaxMarginObjective, EqualsBruteForceAndItsSubgradientFiniteDifferences) {
  const auto [mode, tie, class_weights] = GetParam();
  std::mt19937 rng(555 + static_cast<int>(mode) * 7 + static_cast<int>(tie) * 3 + (class_weights ? 1 : 0));
  ObjectiveOptions o;
  o.kind = ObjectiveKind::kMaxMargin;
  o.l2_node = 0.3;
  o.l2_edge = 0.7;
  o.num_threads = 1;
  if (class_weights) o.class_weights = {{0.5, 2.0, 1.25}};
  // Random points until the loss-augmented maximum of every graph is unique
  // with a margin that the finite differences cannot cross.
  for (int attempt = 0; attempt < 20; ++attempt) {
    const CrfModel model = random_model(mode, tie, rng, 1.0);
    const auto data = random_dataset(model, 10, mode != UnaryMode::kLinear, rng);
    double gap = 0.0;
    const double reference = brute_force_hinge(model, data, o, &gap);
    if (gap < 1e-3) continue;
    const auto obj = make_objective(model, data, o);
    EXPECT_FALSE(obj->smooth());
    const std::vector<double> w(model.parameters().begin(), model.parameters().end());
    std::vector<double> grad(w.size());
    const double value = obj->evaluate(w, grad);
    EXPECT_NEAR(value, reference, 1e-10 * std::max(1.0, std::abs(value)));
    EXPECT_GE(value, l2_term(model, w, o) - 1e-12);
    expect_gradient_matches_finite_differences(*obj, w);
    return;
  }
  FAIL() << "no random point with a unique loss-augmented maximum";
}

std::string mm_case_name(const ::testing::TestParamInfo<Case>& info) {
  const auto [mode, tie, cw] = info.param;
  return to_string(mode) + "_" + to_string(tie) + (cw ? "_classweights" : "");
}

INSTANTIATE_TEST_SUITE_P(EveryUnaryModeAndTie, MaxMarginObjective,
                         ::testing::Combine(::testing::Values(UnaryMode::kLinear, UnaryMode::kConfidenceScaled,
                                                              UnaryMode::kConfidencePrior,
                                                              UnaryMode::kConfidenceFeatures),
                                            ::testing::ValuesIn(kTies), ::testing::Bool()),
                         mm_case_name);

TEST(MaxMarginObjective, ExactSolversAgreeAndAnApproximateOneGivesALowerBound) {
  std::mt19937 rng(17);
  const CrfModel model = random_model(UnaryMode::kConfidenceScaled, TieKind::kFull, rng, 1.0);
  const auto data = random_dataset(model, 15, true, rng);
  ObjectiveOptions o;
  o.kind = ObjectiveKind::kMaxMargin;
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  const double jt = make_objective(model, data, o)->evaluate(w);
  o.loss_augmented_method = "brute-force";
  const double bf = make_objective(model, data, o)->evaluate(w);
  o.loss_augmented_method = "icm";
  const double icm = make_objective(model, data, o)->evaluate(w);
  EXPECT_NEAR(jt, brute_force_hinge(model, data, o), 1e-10);
  EXPECT_NEAR(bf, jt, 1e-10);
  EXPECT_LE(icm, jt + 1e-12);
  EXPECT_GE(icm, l2_term(model, w, o));
}

// The pattern of CrfTrainer.RecoversAModelAsAccurateAsTheTrueOne: graphs of
// 6 nodes (3^6 joint states: exact sampling and exact MAP by enumeration)
// whose labels are drawn exactly from a known CRF. With `forest`, each node
// joins a random earlier one instead (trees: every objective but the
// pseudo-likelihood is then exact or, for max-margin, has an exact MAP).
std::vector<LabelledCrfGraph> sample_dataset(const CrfModel& truth, int count, std::mt19937& rng, bool forest = false) {
  if (!forest) return testing::sampled_graphs(truth, count, 6, 0.5, true, 4, rng);
  std::vector<LabelledCrfGraph> out;
  for (int g = 0; g < count; ++g) {
    LabelledCrfGraph lg = random_tree(truth, 6, true, false, rng);
    lg.labels = exact_sample(instantiate(truth, lg.graph), rng);
    out.push_back(std::move(lg));
  }
  return out;
}

// The known CRF of CrfTrainer.RecoversAModelAsAccurateAsTheTrueOne: unary
// weights of moderate strength, pairwise weights favouring equal labels on
// edges with a large feature, an asymmetric bias.
CrfModel known_crf() {
  CrfModel truth = small_model(3, 2, 1, UnaryMode::kConfidenceScaled, TieKind::kFull);
  std::vector<double> w(static_cast<std::size_t>(truth.num_parameters()), 0.0);
  const double unary[3][3] = {{1.5, -0.5, 0.3}, {-1.0, 1.2, 0.0}, {0.2, 0.4, -0.6}};
  for (int l = 0; l < 3; ++l)
    for (int f = 0; f < 3; ++f) w[static_cast<std::size_t>(l * 3 + f)] = unary[l][f];
  const auto idx = truth.edge_parameter_index(0);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const std::size_t base = (static_cast<std::size_t>(a) + 3u * static_cast<std::size_t>(b)) * 2u;
      w[static_cast<std::size_t>(idx[base + 0])] = a == b ? 0.8 : -0.3;
      w[static_cast<std::size_t>(idx[base + 1])] = a == b ? 0.6 : (a < b ? 0.2 : -0.4);
    }
  truth.set_parameters(w);
  return truth;
}

struct Recovery {
  TrainingSummary summary;
  double true_accuracy = 0.0;
  double learnt_accuracy = 0.0;
};

// Trains a fresh model with `kind` on 400 sampled graphs and scores it and
// the true model by exact MAP on 300 held-out graphs.
Recovery recover(ObjectiveKind kind, bool forest) {
  std::mt19937 rng(2024);
  const CrfModel truth = known_crf();
  const auto train_set = sample_dataset(truth, 400, rng, forest);
  const auto test_set = sample_dataset(truth, 300, rng, forest);
  CrfModel learnt = small_model(3, 2, 1, UnaryMode::kConfidenceScaled, TieKind::kFull);
  ObjectiveOptions po;
  po.kind = kind;
  po.l2_node = 1e-4;
  po.l2_edge = 1e-4;
  TrainerOptions to;
  to.ftol_rel = 1e-9;
  to.max_evaluations = kind == ObjectiveKind::kMaxMargin ? 300 : 500;
  Recovery r;
  // No standardisation, so the learnt weights are comparable with the true ones.
  r.summary = train(learnt, train_set, po, to, /*standardize=*/false);
  r.true_accuracy = map_accuracy(truth, test_set);
  r.learnt_accuracy = map_accuracy(learnt, test_set);
  return r;
}

class KnownCrfRecovery : public ::testing::TestWithParam<ObjectiveKind> {};

TEST_P(KnownCrfRecovery, LearntModelIsAsAccurateAsTheTrueOne) {
  const ObjectiveKind kind = GetParam();
  const Recovery r = recover(kind, /*forest=*/false);
  RecordProperty("true_model_accuracy", std::to_string(r.true_accuracy));
  RecordProperty("learnt_model_accuracy", std::to_string(r.learnt_accuracy));
  EXPECT_EQ(r.summary.objective, to_string(kind));
  EXPECT_LT(r.summary.final_objective, r.summary.initial_objective);
  EXPECT_GT(r.true_accuracy, 0.6);
  // These graphs have loops and strong couplings. Bethe and TRW meet the
  // bound with their default of one clamped variable per graph; without it
  // their fits are biased (docs/pgm/training.md, "Recovering a known CRF").
  EXPECT_TRUE(r.summary.success) << r.summary.termination;
  EXPECT_NEAR(r.learnt_accuracy, r.true_accuracy, 0.015)
      << "true " << r.true_accuracy << " learnt " << r.learnt_accuracy << ", " << r.summary.evaluations
      << " evaluations, " << r.summary.termination;
}

INSTANTIATE_TEST_SUITE_P(EveryObjective, KnownCrfRecovery, ::testing::ValuesIn(objective_kinds()),
                         [](const ::testing::TestParamInfo<ObjectiveKind>& info) {
                           std::string n = to_string(info.param);
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(KnownCrfRecovery, BetheAndTrwOnForestsAreAsAccurateAsTheTrueModel) {
  for (ObjectiveKind kind : {ObjectiveKind::kBethe, ObjectiveKind::kTrw}) {
    const Recovery r = recover(kind, /*forest=*/true);
    EXPECT_TRUE(r.summary.success) << to_string(kind) << ": " << r.summary.termination;
    EXPECT_NEAR(r.learnt_accuracy, r.true_accuracy, 0.015)
        << to_string(kind) << ": true " << r.true_accuracy << " learnt " << r.learnt_accuracy;
  }
}

TEST(MakeObjective, BuildsEveryKind) {
  std::mt19937 rng(3);
  const CrfModel model = random_model(UnaryMode::kConfidenceScaled, TieKind::kSymmetric, rng);
  const auto data = random_dataset(model, 7, true, rng);
  for (ObjectiveKind kind : objective_kinds()) {
    EXPECT_EQ(parse_objective_kind(to_string(kind)), kind);
    ObjectiveOptions o;
    o.kind = kind;
    const auto obj = make_objective(model, data, o);
    ASSERT_NE(obj, nullptr);
    EXPECT_EQ(obj->num_parameters(), model.num_parameters()) << to_string(kind);
    EXPECT_EQ(obj->num_graphs(), 7) << to_string(kind);
    EXPECT_EQ(obj->smooth(), kind != ObjectiveKind::kMaxMargin) << to_string(kind);
    const std::vector<double> w(model.parameters().begin(), model.parameters().end());
    std::vector<double> g(w.size());
    EXPECT_TRUE(std::isfinite(obj->evaluate(w, g))) << to_string(kind);
    EXPECT_THROW(obj->evaluate(std::vector<double>(w.size() + 1, 0.0)), ModelError) << to_string(kind);
  }
  EXPECT_THROW(parse_objective_kind("hinge"), OptionsError);
}

TEST(MakeObjective, ResultIsBitIdenticalForOneAndManyThreads) {
  std::mt19937 rng(77);
  const CrfModel model = random_model(UnaryMode::kConfidenceScaled, TieKind::kSymmetric, rng);
  const auto data = random_dataset(model, 41, true, rng);
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  for (ObjectiveKind kind : objective_kinds()) {
    ObjectiveOptions o1;
    o1.kind = kind;
    o1.num_threads = 1;
    ObjectiveOptions o3 = o1;
    o3.num_threads = 3;
    // Twice in sequence: the second evaluation of Bethe and TRW starts from
    // the messages the first left, on whichever thread evaluates the graph.
    const auto obj1 = make_objective(model, data, o1);
    const auto obj3 = make_objective(model, data, o3);
    std::vector<double> v = w;
    for (int round = 0; round < 2; ++round) {
      std::vector<double> g1(w.size());
      std::vector<double> g3(w.size());
      const double v1 = obj1->evaluate(v, g1);
      const double v3 = obj3->evaluate(v, g3);
      EXPECT_EQ(v1, v3) << to_string(kind);
      EXPECT_EQ(g1, g3) << to_string(kind);
      for (std::size_t k = 0; k < v.size(); ++k) v[k] -= 0.1 * g1[k];
    }
  }
}

TEST(MakeObjective, RejectsBadOptions) {
  std::mt19937 rng(4);
  const CrfModel model = random_model(UnaryMode::kLinear, TieKind::kFull, rng);
  const auto data = random_dataset(model, 4, false, rng);
  for (ObjectiveKind kind : objective_kinds()) {
    ObjectiveOptions o;
    o.kind = kind;
    o.l2_edge = -1.0;
    EXPECT_THROW(make_objective(model, data, o), OptionsError) << to_string(kind);
    o = ObjectiveOptions{};
    o.kind = kind;
    o.num_threads = -2;
    EXPECT_THROW(make_objective(model, data, o), OptionsError) << to_string(kind);
    o = ObjectiveOptions{};
    o.kind = kind;
    o.class_weights = {{1.0, 2.0}};  // the node type has three classes
    EXPECT_THROW(make_objective(model, data, o), OptionsError) << to_string(kind);
    o = ObjectiveOptions{};
    o.kind = kind;
    EXPECT_THROW(make_objective(model, std::vector<LabelledCrfGraph>{}, o), ModelError) << to_string(kind);
  }
  ObjectiveOptions o;
  o.kind = ObjectiveKind::kBethe;
  o.bp_max_iterations = 0;
  EXPECT_THROW(make_objective(model, data, o), OptionsError);
  o = ObjectiveOptions{};
  o.kind = ObjectiveKind::kBethe;
  o.bp_damping = 1.0;
  EXPECT_THROW(make_objective(model, data, o), OptionsError);
  for (int clamped : {-1, 17}) {
    o = ObjectiveOptions{};
    o.kind = ObjectiveKind::kTrw;
    o.bp_clamped_variables = clamped;
    EXPECT_THROW(make_objective(model, data, o), OptionsError) << clamped;
  }
  // 3^11 joint labels of the clamped variables of a complete graph of 13.
  o = ObjectiveOptions{};
  o.kind = ObjectiveKind::kBethe;
  o.bp_clamped_variables = 16;
  const std::vector<LabelledCrfGraph> dense{random_graph(model, 13, 1.0, false, rng, "dense")};
  try {
    make_objective(model, dense, o);
    FAIL() << "expected OptionsError";
  } catch (const OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("training graph 0 (group 'dense')"), std::string::npos) << e.what();
  }
  o = ObjectiveOptions{};
  o.kind = ObjectiveKind::kLikelihood;
  o.max_clique_states = 0;
  EXPECT_THROW(make_objective(model, data, o), OptionsError);
  o = ObjectiveOptions{};
  o.kind = ObjectiveKind::kMaxMargin;
  o.loss_augmented_method = "simulated-annealing";
  EXPECT_THROW(make_objective(model, data, o), OptionsError);
  // Class weights have no node-wise meaning for the whole-graph likelihoods.
  for (ObjectiveKind kind : {ObjectiveKind::kLikelihood, ObjectiveKind::kBethe, ObjectiveKind::kTrw}) {
    o = ObjectiveOptions{};
    o.kind = kind;
    o.class_weights = {{1.0, 2.0, 0.5}};
    try {
      make_objective(model, data, o);
      FAIL() << "expected OptionsError for " << to_string(kind);
    } catch (const OptionsError& e) {
      EXPECT_NE(std::string(e.what()).find("class_weights"), std::string::npos) << e.what();
    }
  }
  o = ObjectiveOptions{};
  o.kind = ObjectiveKind::kMaxMargin;
  o.class_weights = {{1.0, 2.0, 0.5}};
  EXPECT_NO_THROW(make_objective(model, data, o));
}

TEST(MakeObjective, NamesAGraphTooWideForTheJunctionTree) {
  std::mt19937 rng(6);
  const CrfModel model = random_model(UnaryMode::kLinear, TieKind::kFull, rng);
  // Every pair of 14 nodes related: one clique of 3^14 (4.8 million) states.
  std::vector<LabelledCrfGraph> data{random_graph(model, 3, 1.0, false, rng, "small"),
                                     random_graph(model, 14, 1.0, false, rng, "wide")};
  ObjectiveOptions o;
  o.kind = ObjectiveKind::kLikelihood;
  try {
    make_objective(model, data, o);
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("training graph 1 (group 'wide')"), std::string::npos) << what;
    EXPECT_NE(what.find("bethe"), std::string::npos) << what;
  }
  o.kind = ObjectiveKind::kMaxMargin;
  EXPECT_THROW(make_objective(model, data, o), ModelError);
  // The approximations take it.
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  for (ObjectiveKind kind : {ObjectiveKind::kBethe, ObjectiveKind::kTrw}) {
    o.kind = kind;
    EXPECT_TRUE(std::isfinite(make_objective(model, data, o)->evaluate(w))) << to_string(kind);
  }
  o.kind = ObjectiveKind::kMaxMargin;
  o.loss_augmented_method = "trw-s";
  EXPECT_TRUE(std::isfinite(make_objective(model, data, o)->evaluate(w)));
}

TEST(SubgradientMethod, HonoursMaxEvaluationsAndKeepsTheBestPoint) {
  std::mt19937 rng(12);
  const CrfModel truth = known_crf();
  const auto data = sample_dataset(truth, 40, rng);
  CrfModel m = small_model(3, 2, 1, UnaryMode::kConfidenceScaled, TieKind::kFull);
  ObjectiveOptions o;
  o.kind = ObjectiveKind::kMaxMargin;
  std::vector<double> seen;
  TrainerOptions to;
  to.max_evaluations = 25;
  to.callback = [&](const TrainingProgress& p) {
    seen.push_back(p.objective);
    EXPECT_EQ(p.evaluation, static_cast<int>(seen.size()));
    EXPECT_LE(p.best_objective, p.objective);
    return true;
  };
  const TrainingSummary s = train(m, data, o, to, false);
  EXPECT_EQ(s.algorithm, "subgradient");
  EXPECT_EQ(s.objective, "max-margin");
  EXPECT_EQ(s.termination, "max_evaluations reached");
  EXPECT_TRUE(s.success);
  EXPECT_EQ(s.evaluations, 25);
  ASSERT_EQ(seen.size(), 25u);
  EXPECT_EQ(s.final_objective, *std::min_element(seen.begin(), seen.end()));
  EXPECT_LT(s.final_objective, s.initial_objective);
  // The model holds the best point: its objective is the reported one.
  const auto obj = make_objective(m, data, o);
  EXPECT_DOUBLE_EQ(obj->evaluate(m.parameters()), s.final_objective);
}

TEST(SubgradientMethod, StopsOnTheCallbackAndNeedsAStoppingCriterion) {
  std::mt19937 rng(13);
  const CrfModel truth = known_crf();
  const auto data = sample_dataset(truth, 20, rng);
  ObjectiveOptions o;
  o.kind = ObjectiveKind::kMaxMargin;
  CrfModel m = small_model(3, 2, 1, UnaryMode::kConfidenceScaled, TieKind::kFull);
  TrainerOptions to;
  to.callback = [](const TrainingProgress& p) { return p.evaluation < 4; };
  const TrainingSummary s = train(m, data, o, to, false);
  EXPECT_EQ(s.termination, "stopped by callback");
  EXPECT_FALSE(s.success);
  EXPECT_EQ(s.evaluations, 4);

  TrainerOptions none;
  none.max_evaluations = 0;
  EXPECT_THROW(train(m, data, o, none, false), OptionsError);
  TrainerOptions bad;
  bad.subgradient_step = 0.0;
  EXPECT_THROW(bad.validate(), OptionsError);
}

}  // namespace
}  // namespace pgm
