#include "pgm/crf_trainer.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "crf_test_util.hpp"
#include "pgm/crf_graph.hpp"

namespace pgm {
namespace {

using testing::exact_map;
using testing::map_accuracy;
using testing::exact_sample;
using testing::random_graph;
using testing::small_model;

// Graphs of 6 nodes (3^6 = 729 joint states: exact sampling and exact MAP by
// enumeration) whose labels are drawn exactly from `truth`.
std::vector<LabelledCrfGraph> sample_dataset(const CrfModel& truth, int count, std::mt19937& rng) {
  std::vector<LabelledCrfGraph> out;
  for (int g = 0; g < count; ++g) {
    LabelledCrfGraph lg = random_graph(truth, 6, 0.5, true, rng, "scene" + std::to_string(g % 4));
    lg.labels = exact_sample(instantiate(truth, lg.graph), rng);
    out.push_back(std::move(lg));
  }
  return out;
}

TEST(CrfTrainer, RecoversAModelAsAccurateAsTheTrueOne) {
  std::mt19937 rng(2024);
  CrfModel truth = small_model(3, 2, 1, UnaryMode::kConfidenceScaled, TieKind::kFull);
  // Unary weights of moderate strength, pairwise weights favouring equal
  // labels on edges with a large first feature.
  std::vector<double> w(static_cast<std::size_t>(truth.num_parameters()), 0.0);
  const double unary[3][3] = {{1.5, -0.5, 0.3}, {-1.0, 1.2, 0.0}, {0.2, 0.4, -0.6}};
  for (int l = 0; l < 3; ++l)
    for (int f = 0; f < 3; ++f) w[static_cast<std::size_t>(l * 3 + f)] = unary[l][f];
  const auto idx = truth.edge_parameter_index(0);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const std::size_t base = (static_cast<std::size_t>(a) + 3u * static_cast<std::size_t>(b)) * 2u;
      w[static_cast<std::size_t>(idx[base + 0])] = a == b ? 0.8 : -0.3;          // g0
      w[static_cast<std::size_t>(idx[base + 1])] = a == b ? 0.6 : (a < b ? 0.2 : -0.4);  // bias, asymmetric
    }
  truth.set_parameters(w);

  const auto train_set = sample_dataset(truth, 600, rng);
  const auto test_set = sample_dataset(truth, 200, rng);

  CrfModel learnt = small_model(3, 2, 1, UnaryMode::kConfidenceScaled, TieKind::kFull);
  PseudoLikelihoodOptions po;
  po.l2_node = 1e-4;
  po.l2_edge = 1e-4;
  TrainerOptions to;
  to.ftol_rel = 1e-9;
  to.max_evaluations = 500;
  // No standardisation, so the learnt weights are comparable with the true ones.
  const TrainingSummary s = train(learnt, train_set, po, to, /*standardize=*/false);
  EXPECT_TRUE(s.success) << s.termination;
  EXPECT_LT(s.final_objective, s.initial_objective);
  EXPECT_EQ(s.num_parameters, truth.num_parameters());

  const double true_acc = map_accuracy(truth, test_set);
  const double learnt_acc = map_accuracy(learnt, test_set);
  RecordProperty("true_model_accuracy", std::to_string(true_acc));
  RecordProperty("learnt_model_accuracy", std::to_string(learnt_acc));
  EXPECT_GT(true_acc, 0.6);
  EXPECT_NEAR(learnt_acc, true_acc, 0.03) << "true " << true_acc << " learnt " << learnt_acc;
  // The weights themselves come back roughly (pseudo-likelihood is consistent).
  double err = 0.0;
  double norm = 0.0;
  for (int k = 0; k < truth.num_parameters(); ++k) {
    const double d = learnt.parameters()[static_cast<std::size_t>(k)] - truth.parameters()[static_cast<std::size_t>(k)];
    err += d * d;
    norm += truth.parameters()[static_cast<std::size_t>(k)] * truth.parameters()[static_cast<std::size_t>(k)];
  }
  EXPECT_LT(std::sqrt(err / norm), 0.35);
}

TEST(CrfTrainer, TiesHoldAfterTraining) {
  std::mt19937 rng(11);
  for (TieKind tie : {TieKind::kSymmetric, TieKind::kTranspose, TieKind::kDiagonal}) {
    CrfModel truth = small_model(3, 1, 2, UnaryMode::kLinear, TieKind::kFull);
    testing::randomize_weights(truth, rng);
    const auto data = sample_dataset(truth, 60, rng);
    CrfModel m = small_model(3, 1, 2, UnaryMode::kLinear, tie);
    TrainerOptions to;
    to.max_evaluations = 60;
    train(m, data, PseudoLikelihoodOptions{}, to);
    const Eigen::MatrixXd t0 = m.pairwise_weights(0, 0);
    const Eigen::MatrixXd t1 = m.pairwise_weights(0, 1);
    EXPECT_GT(t0.cwiseAbs().maxCoeff(), 0.0);
    if (tie == TieKind::kSymmetric) {
      EXPECT_EQ(t0, t0.transpose());
    }
    if (tie == TieKind::kTranspose) {
      EXPECT_EQ(t0, t1.transpose());
    }
    if (tie == TieKind::kDiagonal) {
      EXPECT_EQ(t0, Eigen::MatrixXd(t0.diagonal().asDiagonal()));
    }
  }
}

TEST(CrfTrainer, CallbackSeesEveryEvaluationAndCanStop) {
  std::mt19937 rng(5);
  CrfModel truth = small_model(3, 2, 1, UnaryMode::kLinear, TieKind::kFull);
  testing::randomize_weights(truth, rng);
  const auto data = sample_dataset(truth, 40, rng);
  CrfModel m = small_model(3, 2, 1, UnaryMode::kLinear, TieKind::kFull);
  int calls = 0;
  TrainerOptions to;
  to.callback = [&](const TrainingProgress& p) {
    ++calls;
    EXPECT_EQ(p.evaluation, calls);
    EXPECT_TRUE(std::isfinite(p.objective));
    EXPECT_GE(p.gradient_norm, 0.0);
    EXPECT_LE(p.best_objective, p.objective);
    return p.evaluation < 5;
  };
  const TrainingSummary s = train(m, data, PseudoLikelihoodOptions{}, to);
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(s.evaluations, 5);
  EXPECT_EQ(s.termination, "stopped by callback");
}

TEST(CrfTrainer, MaxEvaluationsAndAlgorithmsAreHonoured) {
  std::mt19937 rng(6);
  CrfModel truth = small_model(2, 1, 1, UnaryMode::kLinear, TieKind::kFull);
  testing::randomize_weights(truth, rng);
  const auto data = sample_dataset(truth, 30, rng);
  for (Optimizer o : {Optimizer::kLbfgs, Optimizer::kTnewton, Optimizer::kVarmetric, Optimizer::kMma, Optimizer::kCcsaq}) {
    CrfModel m = small_model(2, 1, 1, UnaryMode::kLinear, TieKind::kFull);
    TrainerOptions to;
    to.algorithm = o;
    to.max_evaluations = 7;
    to.ftol_rel = 0.0;
    const TrainingSummary s = train(m, data, PseudoLikelihoodOptions{}, to);
    EXPECT_LE(s.evaluations, 7) << to_string(o);
    EXPECT_EQ(s.algorithm, to_string(o));
    EXPECT_LE(s.final_objective, s.initial_objective) << to_string(o);
    EXPECT_EQ(parse_optimizer(to_string(o)), o);
  }
  EXPECT_THROW(parse_optimizer("newton"), OptionsError);
  TrainerOptions bad;
  bad.ftol_rel = -1.0;
  EXPECT_THROW(bad.validate(), OptionsError);
}

}  // namespace
}  // namespace pgm
