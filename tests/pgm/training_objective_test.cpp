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

namespace pgm {
namespace {

using testing::enumerate;
using testing::exact_map;
using testing::exact_sample;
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
    if (a[i] != g.labels[i]) d += o.class_weights.empty() ? 1.0 : o.class_weights[0][static_cast<std::size_t>(g.labels[i])];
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

class BetheObjective : public ::testing::TestWithParam<Case> {};

TEST_P(BetheObjective, EqualsTheLikelihoodOnTreesAndItsGradientFiniteDifferences) {
  const auto [mode, tie, l2] = GetParam();
  std::mt19937 rng(99 + static_cast<int>(mode) * 7 + static_cast<int>(tie) * 3 + (l2 ? 1 : 0));
  const CrfModel model = random_model(mode, tie, rng);
  std::vector<LabelledCrfGraph> data;
  for (int g = 0; g < 10; ++g) data.push_back(random_tree(model, 1 + g % 7, mode != UnaryMode::kLinear, g % 3 == 2, rng));
  ObjectiveOptions o;
  o.l2_node = l2 ? 0.3 : 0.0;
  o.l2_edge = l2 ? 0.7 : 0.0;
  o.num_threads = 1;
  o.bp_tolerance = 1e-13;
  o.kind = ObjectiveKind::kLikelihood;
  const auto exact = make_objective(model, data, o);
  o.kind = ObjectiveKind::kBethe;
  const auto bethe = make_objective(model, data, o);
  EXPECT_TRUE(bethe->smooth());
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  std::vector<double> ge(w.size());
  std::vector<double> gb(w.size());
  const double ve = exact->evaluate(w, ge);
  const double vb = bethe->evaluate(w, gb);
  EXPECT_NEAR(vb, ve, 1e-9 * std::max(1.0, std::abs(ve)));
  for (std::size_t k = 0; k < w.size(); ++k) EXPECT_NEAR(gb[k], ge[k], 1e-9) << "weight " << k;
  expect_gradient_matches_finite_differences(*bethe, w);
}

INSTANTIATE_TEST_SUITE_P(EveryUnaryModeAndTie, LikelihoodObjective,
                         ::testing::Combine(::testing::Values(UnaryMode::kLinear, UnaryMode::kConfidenceScaled,
                                                              UnaryMode::kConfidencePrior),
                                            ::testing::ValuesIn(kTies), ::testing::Bool()),
                         case_name);
INSTANTIATE_TEST_SUITE_P(EveryUnaryModeAndTie, BetheObjective,
                         ::testing::Combine(::testing::Values(UnaryMode::kLinear, UnaryMode::kConfidenceScaled,
                                                              UnaryMode::kConfidencePrior),
                                            ::testing::ValuesIn(kTies), ::testing::Bool()),
                         case_name);

TEST(LikelihoodObjective, GradientIsRightWithTwoNodeTypesOfDifferentClassCounts) {
  NodeType a{"table_item", {"mug", "plate"}, {"size"}, true, UnaryMode::kConfidenceScaled, 1e-6};
  NodeType b{"tool", {"pen", "knife", "spoon"}, {"size", "length"}, false, UnaryMode::kLinear, 1e-6};
  EdgeType ab{"ab", 0, 1, {"dist"}, true, {}};
  EdgeType bb{"bb", 1, 1, {"dist", "angle"}, false, {WeightTie{TieKind::kSymmetric, -1}, WeightTie{TieKind::kFull, -1}}};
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
                                                              UnaryMode::kConfidencePrior),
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
  std::vector<LabelledCrfGraph> out;
  for (int g = 0; g < count; ++g) {
    LabelledCrfGraph lg = forest ? random_tree(truth, 6, true, false, rng)
                                 : random_graph(truth, 6, 0.5, true, rng, "scene" + std::to_string(g % 4));
    lg.labels = exact_sample(instantiate(truth, lg.graph), rng);
    out.push_back(std::move(lg));
  }
  return out;
}

double map_accuracy(const CrfModel& model, const std::vector<LabelledCrfGraph>& data) {
  int correct = 0;
  int total = 0;
  for (const LabelledCrfGraph& g : data) {
    const Assignment a = exact_map(instantiate(model, g.graph));
    for (std::size_t i = 0; i < a.size(); ++i) {
      correct += a[i] == g.labels[i];
      ++total;
    }
  }
  return static_cast<double>(correct) / total;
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
  // These graphs have loops and strong couplings: loopy BP misses log Z by up
  // to 2.5 nats on some of them and does not converge on about 4 % within
  // 200 sweeps, so the Bethe gradient is not that of its value everywhere
  // (L-BFGS may end on a failed line search, keeping the best point) and the
  // Bethe fit is biased: measured 1.6 points below the true model here. It is
  // held to 3 points on these graphs and to 1.5 on forests (below), where it
  // is exact.
  const bool bethe = kind == ObjectiveKind::kBethe;
  if (!bethe) {
    EXPECT_TRUE(r.summary.success) << r.summary.termination;
  }
  EXPECT_NEAR(r.learnt_accuracy, r.true_accuracy, bethe ? 0.03 : 0.015)
      << "true " << r.true_accuracy << " learnt " << r.learnt_accuracy << ", " << r.summary.evaluations
      << " evaluations, " << r.summary.termination;
}

INSTANTIATE_TEST_SUITE_P(EveryObjective, KnownCrfRecovery, ::testing::ValuesIn(objective_kinds()),
                         [](const ::testing::TestParamInfo<ObjectiveKind>& info) {
                           std::string n = to_string(info.param);
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(KnownCrfRecovery, BetheOnForestsIsAsAccurateAsTheTrueModel) {
  const Recovery r = recover(ObjectiveKind::kBethe, /*forest=*/true);
  EXPECT_TRUE(r.summary.success) << r.summary.termination;
  EXPECT_NEAR(r.learnt_accuracy, r.true_accuracy, 0.015) << "true " << r.true_accuracy << " learnt " << r.learnt_accuracy;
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
    std::vector<double> g1(w.size());
    std::vector<double> g3(w.size());
    const double v1 = make_objective(model, data, o1)->evaluate(w, g1);
    const double v3 = make_objective(model, data, o3)->evaluate(w, g3);
    EXPECT_EQ(v1, v3) << to_string(kind);
    EXPECT_EQ(g1, g3) << to_string(kind);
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
  o = ObjectiveOptions{};
  o.kind = ObjectiveKind::kLikelihood;
  o.max_clique_states = 0;
  EXPECT_THROW(make_objective(model, data, o), OptionsError);
  o = ObjectiveOptions{};
  o.kind = ObjectiveKind::kMaxMargin;
  o.loss_augmented_method = "simulated-annealing";
  EXPECT_THROW(make_objective(model, data, o), OptionsError);
  // Class weights have no node-wise meaning for the whole-graph likelihoods.
  for (ObjectiveKind kind : {ObjectiveKind::kLikelihood, ObjectiveKind::kBethe}) {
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
  o.kind = ObjectiveKind::kBethe;
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  EXPECT_TRUE(std::isfinite(make_objective(model, data, o)->evaluate(w)));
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
