#include "pgm/mean_field.hpp"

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

TEST(MeanField, BoundNeverExceedsTheExactLogZ) {
  std::mt19937 rng(113);
  for (int trial = 0; trial < 40; ++trial) {
    const int kind = trial % 4;
    FactorGraph g;
    if (kind == 0) g = testing::random_pairwise(9, 3, testing::grid_edges(3, 3), 2.0, rng);
    if (kind == 1) g = testing::random_pairwise(6, 3, testing::complete_edges(6), 2.0, rng);
    if (kind == 2) g = testing::random_pairwise(8, 2, testing::chain_edges(8), 3.0, rng);
    if (kind == 3) {
      g = testing::random_pairwise(6, 2, testing::star_edges(6), 1.0, rng);
      Eigen::ArrayXd t(8);
      for (int k = 0; k < 8; ++k) t[k] = std::uniform_real_distribution<double>(-2.0, 2.0)(rng);
      g.add_factor({1, 3, 5}, t);
      g.add_factor({}, Eigen::ArrayXd::Constant(1, 0.75));
    }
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

TEST(MeanField, IsCloseToTheExactMarginalsUnderWeakCoupling) {
  std::mt19937 rng(137);
  FactorGraph g = testing::random_pairwise(9, 3, {}, 1.5, rng);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (const auto& [i, j] : testing::grid_edges(3, 3)) {
    Eigen::MatrixXd t(3, 3);
    for (int a = 0; a < 9; ++a) t(a % 3, a / 3) = u(rng);
    g.add_pairwise(i, j, t);
  }
  const auto exact = testing::enumerate(g);
  const MarginalResult r = MeanField().solve_marginals(g);
  for (std::size_t v = 0; v < exact.marginals.size(); ++v) {
    EXPECT_LT((r.variable_beliefs[v] - exact.marginals[v]).abs().maxCoeff(), 0.02);
  }
  EXPECT_NEAR(*r.log_z, exact.log_z, 0.01);
  EXPECT_LE(*r.log_z, exact.log_z);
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
