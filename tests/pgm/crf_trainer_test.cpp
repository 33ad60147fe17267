#include "pgm/crf_trainer.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "crf_test_util.hpp"
#include "pgm/crf_graph.hpp"
#include "pgm/pseudo_likelihood.hpp"

namespace pgm {
namespace {

using testing::exact_map;
using testing::map_accuracy;
using testing::small_model;

// Graphs of 6 nodes (3^6 = 729 joint states: exact sampling and exact MAP by
// enumeration) whose labels are drawn exactly from `truth`.
std::vector<LabelledCrfGraph> sample_dataset(const CrfModel& truth, int count, std::mt19937& rng) {
  return testing::sampled_graphs(truth, count, 6, 0.5, true, 4, rng);
}

Eigen::VectorXd as_vector(std::span<const double> w) {
  return Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
}
double value_of(const TrainingObjective& j, const Eigen::VectorXd& w) {
  return j.evaluate(std::span<const double>(w.data(), static_cast<std::size_t>(w.size())));
}
Eigen::VectorXd gradient_of(const TrainingObjective& j, const Eigen::VectorXd& w) {
  Eigen::VectorXd g(w.size());
  j.evaluate(std::span<const double>(w.data(), static_cast<std::size_t>(w.size())),
             std::span<double>(g.data(), static_cast<std::size_t>(g.size())));
  return g;
}

// The Hessian of J by central differences of its analytic gradient, symmetrised.
Eigen::MatrixXd hessian_of(const TrainingObjective& j, const Eigen::VectorXd& w) {
  const double h = 1e-5;
  Eigen::MatrixXd hess(w.size(), w.size());
  for (Eigen::Index k = 0; k < w.size(); ++k) {
    Eigen::VectorXd p = w;
    Eigen::VectorXd m = w;
    p[k] += h;
    m[k] -= h;
    hess.col(k) = (gradient_of(j, p) - gradient_of(j, m)) / (2.0 * h);
  }
  return 0.5 * (hess + hess.transpose());
}

// Newton's method with a backtracking line search from w until the gradient
// vanishes to round-off: a minimiser independent of the trainer's NLopt.
Eigen::VectorXd newton_minimum(const TrainingObjective& j, Eigen::VectorXd w) {
  for (int it = 0; it < 50; ++it) {
    const Eigen::VectorXd g = gradient_of(j, w);
    if (g.norm() < 1e-12) break;
    const Eigen::VectorXd step = hessian_of(j, w).ldlt().solve(-g);
    const double f0 = value_of(j, w);
    double t = 1.0;
    while (t > 1e-6 && value_of(j, w + t * step) > f0 + 1e-4 * t * g.dot(step)) t *= 0.5;
    w += t * step;
  }
  return w;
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
      w[static_cast<std::size_t>(idx[base + 0])] = a == b ? 0.8 : -0.3;                  // g0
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

  // The weights. Adding a constant to every entry of an edge feature's
  // matrix theta_f adds the same amount to the score of every labelling, so
  // the pseudo-likelihood cannot see it (nor any likelihood): raw weights are
  // identifiable only up to these two gauge directions n_f, and the learnt
  // matrices take the mean that l2 prefers (0), not the truth's (0.07 and
  // 0.13). They are compared after centring each matrix, w -> C w with
  // C = I - sum_f n_f n_f^T / 9. The unary weights need no centring: scaled
  // by each node's confidences, a shift of w_l over the classes changes the
  // scores.
  const int np = truth.num_parameters();
  const Eigen::VectorXd w_true = as_vector(truth.parameters());
  const Eigen::VectorXd w_learnt = as_vector(learnt.parameters());
  Eigen::MatrixXd centre = Eigen::MatrixXd::Identity(np, np);
  std::vector<Eigen::VectorXd> gauge;
  for (int f = 0; f < 2; ++f) {
    Eigen::VectorXd n = Eigen::VectorXd::Zero(np);
    for (int ab = 0; ab < 9; ++ab) n[idx[static_cast<std::size_t>(ab * 2 + f)]] = 1.0;
    centre -= n * n.transpose() / 9.0;
    gauge.push_back(n);
  }
  PseudoLikelihoodOptions unregularised = po;
  unregularised.l2_node = unregularised.l2_edge = 0.0;
  unregularised.num_threads = 1;
  PseudoLikelihoodOptions regularised = po;
  regularised.num_threads = 1;
  const PseudoLikelihood j0(learnt, train_set, unregularised);
  const PseudoLikelihood j(learnt, train_set, regularised);
  for (const Eigen::VectorXd& n : gauge) EXPECT_NEAR(value_of(j0, w_learnt + 0.7 * n), value_of(j0, w_learnt), 1e-12);
  // The gradient the minimisers below rely on, against central differences.
  const Eigen::VectorXd g_true = gradient_of(j, w_true);
  for (int k = 0; k < np; ++k) {
    Eigen::VectorXd p = w_true;
    Eigen::VectorXd m = w_true;
    p[k] += 1e-6;
    m[k] -= 1e-6;
    const double fd = (value_of(j, p) - value_of(j, m)) / 2e-6;
    EXPECT_NEAR(g_true[k], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "weight " << k;
  }

  // 1. The trainer found the minimum of J. Newton's method gives it
  // independently; the Hessian of J0 is zero exactly along the gauge and at
  // least lambda_3 > 0 across it, so J is strongly convex with modulus
  // mu = lambda_3 + l2 across the gauge. The trainer stops once a step
  // changes J by less than ftol_rel |J|; converging superlinearly, L-BFGS is
  // then within that of the minimum, so |C (w - w*)| <= sqrt(2 ftol_rel |J*| / mu).
  const Eigen::VectorXd w_star = newton_minimum(j, Eigen::VectorXd::Zero(np));
  const double j_star = value_of(j, w_star);
  EXPECT_LT(gradient_of(j, w_star).norm(), 1e-10);
  const Eigen::MatrixXd h = hessian_of(j, w_star);
  const Eigen::VectorXd h0_eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(hessian_of(j0, w_star)).eigenvalues();
  EXPECT_LT(std::abs(h0_eigenvalues[0]), 1e-8);
  EXPECT_LT(std::abs(h0_eigenvalues[1]), 1e-8);
  ASSERT_GT(h0_eigenvalues[2], 1e-3);
  const double mu = h0_eigenvalues[2] + std::min(po.l2_node, po.l2_edge);
  const double gap = value_of(j, w_learnt) - j_star;
  EXPECT_GE(gap, -1e-12);
  EXPECT_LE(gap, to.ftol_rel * std::abs(j_star));
  EXPECT_LE((centre * (w_learnt - w_star)).cwiseAbs().maxCoeff(), std::sqrt(2.0 * to.ftol_rel * std::abs(j_star) / mu));

  // 2. The minimum is as close to the truth as 600 graphs allow. With
  // per-graph losses l_g and scores s_g = grad l_g (of mean zero at the truth,
  // the data being drawn from it), w* - w_true is asymptotically normal with
  // mean -H^-1 l2 w_true (the shrinkage of l2) and covariance
  // H^-1 V H^-1 / G, V = Cov(s_g), H = Hessian of J (the sandwich of an
  // M-estimator), estimated at w*. Each centred weight is held to five
  // standard errors, and the whole centred vector to the chi-square quantile
  // of probability 1e-6 with 25 = 27 - 2 degrees of freedom (73.9). Standard
  // errors here run from 0.05 (edge weights) to 0.31 (the unary biases): an
  // error of 35 % of |w_true| in a random direction fails both checks.
  const auto num_graphs = static_cast<double>(train_set.size());
  Eigen::MatrixXd scores(np, static_cast<Eigen::Index>(train_set.size()));
  for (std::size_t g = 0; g < train_set.size(); ++g) {
    const PseudoLikelihood one(learnt, std::span<const LabelledCrfGraph>(&train_set[g], 1), unregularised);
    scores.col(static_cast<Eigen::Index>(g)) = gradient_of(one, w_star);
  }
  const Eigen::MatrixXd centred_scores = scores.colwise() - scores.rowwise().mean();
  const Eigen::MatrixXd v = centred_scores * centred_scores.transpose() / num_graphs;
  const Eigen::MatrixXd h_inv = h.inverse();
  const Eigen::MatrixXd covariance = centre * h_inv * v * h_inv * centre.transpose() / num_graphs;
  Eigen::VectorXd l2_w = w_true;
  for (int k = 0; k < np; ++k) l2_w[k] *= k < truth.num_node_parameters() ? po.l2_node : po.l2_edge;
  const Eigen::VectorXd error = centre * (w_learnt - w_true) + centre * h_inv * l2_w;
  for (int k = 0; k < np; ++k) {
    EXPECT_LE(std::abs(error[k]), 5.0 * std::sqrt(covariance(k, k))) << "weight " << k;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> cov_eigen(covariance);
  double chi_square = 0.0;
  int rank = 0;
  for (int k = 0; k < np; ++k) {
    if (cov_eigen.eigenvalues()[k] <= 1e-9 * cov_eigen.eigenvalues().maxCoeff()) continue;
    ++rank;
    chi_square += std::pow(cov_eigen.eigenvectors().col(k).dot(error), 2) / cov_eigen.eigenvalues()[k];
  }
  EXPECT_EQ(rank, np - 2);
  EXPECT_LE(chi_square, 73.9);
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
  for (Optimizer o :
       {Optimizer::kLbfgs, Optimizer::kTnewton, Optimizer::kVarmetric, Optimizer::kMma, Optimizer::kCcsaq}) {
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
