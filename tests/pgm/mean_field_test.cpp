#include "pgm/mean_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "enumerate.hpp"

namespace pgm {
namespace {

// L(q) = E_q[log p~(x)] + H(q) of the factorised q, by enumeration.
double evidence_lower_bound(const FactorGraph& g, const std::vector<Eigen::ArrayXd>& q) {
  double l = 0.0;
  testing::for_each_assignment(g, [&](const Assignment& x) {
    double p = 1.0;
    for (int v = 0; v < g.num_variables(); ++v) p *= q[static_cast<std::size_t>(v)][x[static_cast<std::size_t>(v)]];
    if (p > 0.0) l += p * (testing::independent_log_score(g, x) - std::log(p));
  });
  return l;
}

// The starting q of Init::kUnary or Init::kUniform.
std::vector<Eigen::ArrayXd> start_of(const FactorGraph& g, MeanField::Init init) {
  std::vector<Eigen::ArrayXd> q;
  for (int v = 0; v < g.num_variables(); ++v) {
    Eigen::ArrayXd logit = Eigen::ArrayXd::Zero(g.cardinality(v));
    if (init == MeanField::Init::kUnary) {
      for (const Factor& f : g.factors()) {
        if (f.arity() == 1 && f.scope()[0] == v) logit += f.log_table();
      }
    }
    const Eigen::ArrayXd e = (logit - logit.maxCoeff()).exp();
    q.push_back(e / e.sum());
  }
  return q;
}

// Strongly coupled grids, complete graphs and chains, and a star with a
// factor of arity 3 and a constant factor, in turn.
FactorGraph random_model(int trial, std::mt19937& rng) {
  switch (trial % 4) {
    case 0: return testing::random_pairwise(9, 3, testing::grid_edges(3, 3), 2.0, rng);
    case 1: return testing::random_pairwise(6, 3, testing::complete_edges(6), 2.0, rng);
    case 2: return testing::random_pairwise(8, 2, testing::chain_edges(8), 3.0, rng);
    default: {
      FactorGraph g = testing::random_pairwise(6, 2, testing::star_edges(6), 1.0, rng);
      Eigen::ArrayXd t(8);
      for (int k = 0; k < 8; ++k) t[k] = std::uniform_real_distribution<double>(-2.0, 2.0)(rng);
      g.add_factor({1, 3, 5}, t);
      g.add_factor({}, Eigen::ArrayXd::Constant(1, 0.75));
      return g;
    }
  }
}

// Sum of the log-potentials of v's factors at x.
double local_log_score(const FactorGraph& g, const Assignment& x, int v) {
  double s = 0.0;
  for (const Factor& f : g.factors()) {
    if (std::find(f.scope().begin(), f.scope().end(), v) == f.scope().end()) continue;
    std::size_t index = 0;
    std::size_t stride = 1;
    for (std::size_t p = 0; p < f.scope().size(); ++p) {
      index += stride * static_cast<std::size_t>(x[static_cast<std::size_t>(f.scope()[p])]);
      stride *= static_cast<std::size_t>(f.cardinalities()[p]);
    }
    s += f.log_table()[static_cast<Eigen::Index>(index)];
  }
  return s;
}

// The mean-field update of every q_v given the others, by enumeration:
// q_v(a) proportional to exp(E_{q of the others}[log-potentials of v's factors | x_v = a]).
std::vector<Eigen::ArrayXd> mean_field_update(const FactorGraph& g, const std::vector<Eigen::ArrayXd>& q) {
  std::vector<Eigen::ArrayXd> logit;
  for (int v = 0; v < g.num_variables(); ++v) logit.push_back(Eigen::ArrayXd::Zero(g.cardinality(v)));
  testing::for_each_assignment(g, [&](const Assignment& x) {
    for (int v = 0; v < g.num_variables(); ++v) {
      double w = 1.0;
      for (int u = 0; u < g.num_variables(); ++u) {
        if (u != v) w *= q[static_cast<std::size_t>(u)][x[static_cast<std::size_t>(u)]];
      }
      logit[static_cast<std::size_t>(v)][x[static_cast<std::size_t>(v)]] += w * local_log_score(g, x, v);
    }
  });
  for (auto& l : logit) {
    l = (l - l.maxCoeff()).exp();
    l /= l.sum();
  }
  return logit;
}

TEST(MeanField, BoundNeverExceedsTheExactLogZ) {
  std::mt19937 rng(113);
  for (int trial = 0; trial < 40; ++trial) {
    const FactorGraph g = random_model(trial, rng);
    const auto exact = testing::enumerate(g);
    for (auto init : {MeanField::Init::kUnary, MeanField::Init::kUniform}) {
      MeanField::Options o;
      o.init = init;
      const MarginalResult r = MeanField(o).solve_marginals(g);
      ASSERT_TRUE(r.log_z.has_value());
      EXPECT_LE(*r.log_z, exact.log_z + 1e-9) << "trial " << trial;
      // Coordinate ascent never lowers L: the bound is at least that of its start.
      EXPECT_GE(*r.log_z, evidence_lower_bound(g, start_of(g, init)) - 1e-9) << "trial " << trial;
      // And L is the bound of the q it reports.
      EXPECT_NEAR(*r.log_z, evidence_lower_bound(g, r.variable_beliefs), 1e-9) << "trial " << trial;
      for (const auto& b : r.variable_beliefs) EXPECT_NEAR(b.sum(), 1.0, 1e-12);
    }
  }
}

TEST(MeanField, StopsAtAFixedPointOfTheMeanFieldEquations) {
  // When v was last updated, the q_u of its later neighbours were still
  // those of the previous sweep, at most delta = last_change away per entry
  // (L1 distance k_u delta). That moves v's expected log-potential of a
  // factor f by at most (range of f / 2) times the L1 distance of the
  // product of the others' q, and a softmax moves by at most half the largest
  // move of its logits: the residual of the equations at the end is at most
  //   (delta / 4) sum_{f containing v} range(f) sum_{u in f, u != v} k_u.
  std::mt19937 rng(113);
  for (int trial = 0; trial < 20; ++trial) {
    const FactorGraph g = random_model(trial, rng);
    for (auto init : {MeanField::Init::kUnary, MeanField::Init::kUniform}) {
      MeanField::Options o;
      o.init = init;
      const MarginalResult r = MeanField(o).solve_marginals(g);
      ASSERT_TRUE(r.converged);
      ASSERT_LE(r.last_change, o.tolerance);
      const auto update = mean_field_update(g, r.variable_beliefs);
      for (int v = 0; v < g.num_variables(); ++v) {
        double lipschitz = 0.0;
        for (const Factor& f : g.factors()) {
          if (std::find(f.scope().begin(), f.scope().end(), v) == f.scope().end()) continue;
          int others = 0;
          for (VarIndex u : f.scope()) others += u == v ? 0 : g.cardinality(u);
          lipschitz += (f.log_table().maxCoeff() - f.log_table().minCoeff()) * others / 4.0;
        }
        const auto vi = static_cast<std::size_t>(v);
        EXPECT_LE((update[vi] - r.variable_beliefs[vi]).abs().maxCoeff(), lipschitz * r.last_change + 1e-12)
            << "trial " << trial << " variable " << v;
      }
    }
  }
}

TEST(MeanField, IsExactWithoutCouplings) {
  std::mt19937 rng(127);
  FactorGraph g = testing::random_pairwise(5, 4, {}, 2.0, rng);
  const auto exact = testing::enumerate(g);
  const MarginalResult r = MeanField().solve_marginals(g);
  EXPECT_NEAR(*r.log_z, exact.log_z, 1e-12);
  for (std::size_t v = 0; v < exact.marginals.size(); ++v) {
    EXPECT_TRUE(r.variable_beliefs[v].isApprox(exact.marginals[v], 1e-12));
  }
  EXPECT_TRUE(r.converged);
}

TEST(MeanField, RaisesTheBoundWithEverySweep) {
  std::mt19937 rng(131);
  const FactorGraph g = testing::random_pairwise(9, 3, testing::grid_edges(3, 3), 1.5, rng);
  double previous = -std::numeric_limits<double>::infinity();
  for (int iters = 1; iters <= 12; ++iters) {
    MeanField::Options o;
    o.max_iterations = iters;
    o.init = MeanField::Init::kUniform;
    const double bound = *MeanField(o).solve_marginals(g).log_z;
    EXPECT_GE(bound, previous - 1e-12) << "after " << iters << " sweeps";
    previous = bound;
  }
}

TEST(MeanField, ErrorVanishesAsTheSquareOfTheCouplingStrength) {
  // Unaries u_v and couplings eps * theta_ij. Let p0 be the product of the
  // unary distributions and split each theta_ij(a, b) = m + alpha(a) + beta(b)
  // + r(a, b) with every part of zero mean under p0 (r has zero mean over a
  // and over b). Then log Z = log Z0 + eps E0[Theta] + eps^2 / 2 Var0(Theta)
  // + O(eps^3) for Theta = sum theta_ij, Var0(Theta) = sum_v Var0(main effects
  // at v) + sum_ij Var0(r_ij). Mean field reproduces everything but the
  // interactions r at this order, so
  //   log Z - L(q) = KL(q || p) = eps^2 / 2 sum_ij Var0(r_ij) + O(eps^3),
  // and its marginals are the exact ones to first order, off by O(eps^2).
  std::mt19937 rng(137);
  const FactorGraph unaries = testing::random_pairwise(9, 3, {}, 1.5, rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::MatrixXd> theta;
  for (std::size_t e = 0; e < testing::grid_edges(3, 3).size(); ++e) {
    Eigen::MatrixXd t(3, 3);
    for (int a = 0; a < 9; ++a) t(a % 3, a / 3) = u(rng);
    theta.push_back(t);
  }
  const auto p0 = testing::enumerate(unaries).marginals;
  double second_order = 0.0;
  for (std::size_t e = 0; e < theta.size(); ++e) {
    const auto [i, j] = testing::grid_edges(3, 3)[e];
    const Eigen::VectorXd pi = p0[static_cast<std::size_t>(i)].matrix();
    const Eigen::VectorXd pj = p0[static_cast<std::size_t>(j)].matrix();
    const Eigen::MatrixXd& t = theta[e];
    const double m = pi.dot(t * pj);
    const Eigen::VectorXd alpha = (t * pj).array() - m;
    const Eigen::VectorXd beta = (t.transpose() * pi).array() - m;
    const Eigen::MatrixXd r = t - Eigen::MatrixXd::Constant(3, 3, m) - alpha * Eigen::RowVector3d::Ones() -
                              Eigen::Vector3d::Ones() * beta.transpose();
    second_order += 0.5 * pi.dot(r.cwiseProduct(r) * pj);
  }
  ASSERT_GT(second_order, 0.0);
  double previous_marginal_error = 0.0;
  for (double eps : {0.16, 0.08, 0.04, 0.02}) {
    FactorGraph g = unaries;
    for (std::size_t e = 0; e < theta.size(); ++e) {
      const auto [i, j] = testing::grid_edges(3, 3)[e];
      g.add_pairwise(i, j, eps * theta[e]);
    }
    const auto exact = testing::enumerate(g);
    const MarginalResult r = MeanField().solve_marginals(g);
    const double gap = exact.log_z - *r.log_z;
    double marginal_error = 0.0;
    for (std::size_t v = 0; v < exact.marginals.size(); ++v) {
      marginal_error = std::max(marginal_error, (r.variable_beliefs[v] - exact.marginals[v]).abs().maxCoeff());
    }
    EXPECT_GE(gap, 0.0);
    // The O(eps^3) remainder relative to the eps^2 term is O(eps): 0.010 eps
    // to 0.018 eps on this model, bounded here by 0.05 eps.
    EXPECT_NEAR(gap / (second_order * eps * eps), 1.0, 0.05 * eps) << "eps " << eps;
    // O(eps^2): halving eps divides the error by 4 (1 + O(eps)); measured
    // 3.86 to 3.97.
    if (previous_marginal_error > 0.0) {
      EXPECT_NEAR(previous_marginal_error / marginal_error, 4.0, 0.5) << "eps " << eps;
    }
    previous_marginal_error = marginal_error;
  }
}

TEST(MeanField, KeepsMassOffImpossibleLabels) {
  std::mt19937 rng(139);
  FactorGraph g = testing::random_pairwise(5, 3, testing::chain_edges(5), 1.0, rng);
  Eigen::ArrayXd u = Eigen::ArrayXd::Zero(3);
  u[0] = -std::numeric_limits<double>::infinity();
  g.add_unary(3, u);
  const auto exact = testing::enumerate(g);
  const MarginalResult r = MeanField().solve_marginals(g);
  EXPECT_EQ(r.variable_beliefs[3][0], 0.0);
  EXPECT_TRUE(std::isfinite(*r.log_z));
  EXPECT_LE(*r.log_z, exact.log_z + 1e-9);
}

TEST(MeanField, StartsFromAStateOfNonZeroProbabilityWhenItsStartHasNone) {
  // x0 = x1 = x2 enforced by zeros: from the uniform start every label of
  // every variable meets a zero with positive mass, so plain coordinate
  // ascent cannot move (L = -inf). Exact: log Z = log of the 3 agreeing states.
  FactorGraph g;
  g.add_variables(3, 3);
  const double z = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd same = Eigen::MatrixXd::Constant(3, 3, z);
  same.diagonal().setZero();
  g.add_pairwise(0, 1, same);
  g.add_pairwise(1, 2, same);
  Eigen::ArrayXd u(3);
  u << 0.2, 0.5, 0.1;
  g.add_unary(2, u);
  const auto exact = testing::enumerate(g);
  for (auto init : {MeanField::Init::kUnary, MeanField::Init::kUniform}) {
    MeanField::Options o;
    o.init = init;
    const MarginalResult r = MeanField(o).solve_marginals(g);
    ASSERT_TRUE(r.log_z.has_value());
    EXPECT_TRUE(std::isfinite(*r.log_z)) << "log Z bound " << *r.log_z;
    EXPECT_LE(*r.log_z, exact.log_z + 1e-9);
    EXPECT_NEAR(*r.log_z, evidence_lower_bound(g, r.variable_beliefs), 1e-9);
    // Only point masses have finite L here, so L is the log-score of a state.
    EXPECT_LE(*r.log_z, -exact.min_energy + 1e-9);
    EXPECT_TRUE(r.converged);
    const MapResult m = MeanField(o).solve_map(g);
    EXPECT_TRUE(std::isfinite(m.energy));
  }
}

TEST(MeanField, SaysItFailedWhenNoStateHasNonZeroProbability) {
  FactorGraph g;
  g.add_variables(2, 2);
  Eigen::MatrixXd differ(2, 2);
  differ << -std::numeric_limits<double>::infinity(), 0.0, 0.0, -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd same = Eigen::MatrixXd::Zero(2, 2);
  same(0, 1) = same(1, 0) = -std::numeric_limits<double>::infinity();
  g.add_pairwise(0, 1, differ);
  g.add_pairwise(0, 1, same);
  const MarginalResult r = MeanField().solve_marginals(g);
  ASSERT_TRUE(r.log_z.has_value());
  EXPECT_EQ(*r.log_z, -std::numeric_limits<double>::infinity());
  EXPECT_FALSE(r.converged);
}

TEST(MeanField, LabelsByTheLargestBelief) {
  std::mt19937 rng(149);
  const FactorGraph g = testing::random_pairwise(6, 3, testing::chain_edges(6), 1.0, rng);
  const MarginalResult m = MeanField().solve_marginals(g);
  const MapResult r = MeanField().solve_map(g);
  for (std::size_t v = 0; v < m.variable_beliefs.size(); ++v) {
    Eigen::Index best = 0;
    m.variable_beliefs[v].maxCoeff(&best);
    EXPECT_EQ(r.assignment[v], best);
  }
  EXPECT_NEAR(r.energy, g.energy(r.assignment), 1e-12);
}

TEST(MeanField, ValidatesItsOptions) {
  MeanField::Options o;
  o.damping = 1.0;
  EXPECT_THROW(MeanField{o}, OptionsError);
  o = {};
  o.max_iterations = 0;
  EXPECT_THROW(MeanField{o}, OptionsError);
  o = {};
  o.tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(MeanField{o}, OptionsError);
}

}  // namespace
}  // namespace pgm

namespace pgm {
namespace {

TEST(MeanField, ParsesTheNamesOfItsStartingPoints) {
  for (auto i : {MeanField::Init::kUnary, MeanField::Init::kUniform}) {
    EXPECT_EQ(parse_mean_field_init(to_string(i)), i);
  }
  EXPECT_THROW(parse_mean_field_init("random"), OptionsError);
}

}  // namespace
}  // namespace pgm
