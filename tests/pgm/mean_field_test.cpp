#include "pgm/mean_field.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "enumerate.hpp"

namespace pgm {
namespace {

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
      EXPECT_GT(*r.log_z, exact.log_z - 10.0);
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
