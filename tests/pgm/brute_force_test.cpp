#include "pgm/brute_force.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "pgm/inference_error.hpp"

namespace pgm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Two binary variables: unary (log 1, log 3) on x0, pairwise potentials
// [[2, 1], [1, 4]] (rows x0). Hand-computed: weights of (x0, x1):
// (0,0) 1*2 = 2, (1,0) 3*1 = 3, (0,1) 1*1 = 1, (1,1) 3*4 = 12; Z = 18.
FactorGraph hand_model() {
  FactorGraph g;
  g.add_variables(2, 2);
  g.add_unary(0, (Eigen::ArrayXd(2) << 0.0, std::log(3.0)).finished());
  Eigen::MatrixXd p(2, 2);
  p << std::log(2.0), 0.0, 0.0, std::log(4.0);
  g.add_pairwise(0, 1, p);
  return g;
}

TEST(BruteForce, MatchesHandComputedMarginalsAndLogZ) {
  const MarginalResult r = BruteForce().solve_marginals(hand_model());
  ASSERT_TRUE(r.log_z.has_value());
  EXPECT_NEAR(*r.log_z, std::log(18.0), 1e-14);
  EXPECT_NEAR(r.variable_beliefs[0][1], 15.0 / 18.0, 1e-14);
  EXPECT_NEAR(r.variable_beliefs[1][1], 13.0 / 18.0, 1e-14);
  ASSERT_EQ(r.factor_beliefs.size(), 2u);
  // Pairwise belief in table order: (0,0), (1,0), (0,1), (1,1).
  EXPECT_NEAR(r.factor_beliefs[1][0], 2.0 / 18.0, 1e-14);
  EXPECT_NEAR(r.factor_beliefs[1][1], 3.0 / 18.0, 1e-14);
  EXPECT_NEAR(r.factor_beliefs[1][2], 1.0 / 18.0, 1e-14);
  EXPECT_NEAR(r.factor_beliefs[1][3], 12.0 / 18.0, 1e-14);
  EXPECT_TRUE(r.converged);
}

TEST(BruteForce, FindsTheHandComputedMap) {
  const MapResult r = BruteForce().solve_map(hand_model());
  EXPECT_EQ(r.assignment, (Assignment{1, 1}));
  EXPECT_NEAR(r.energy, -std::log(12.0), 1e-14);
  ASSERT_TRUE(r.lower_bound.has_value());
  EXPECT_EQ(*r.lower_bound, r.energy);
}

TEST(BruteForce, BreaksTiesTowardsTheLexicographicallySmallest) {
  FactorGraph g;
  g.add_variables(3, 3);
  // Score 1 for (2, 0, 1) and (1, 2, 0) and (1, 2, 2): the smallest is (1, 2, 0).
  Eigen::ArrayXd t = Eigen::ArrayXd::Zero(27);
  t[2 + 3 * 0 + 9 * 1] = 1.0;
  t[1 + 3 * 2 + 9 * 0] = 1.0;
  t[1 + 3 * 2 + 9 * 2] = 1.0;
  g.add_factor({0, 1, 2}, t);
  EXPECT_EQ(BruteForce().solve_map(g).assignment, (Assignment{1, 2, 0}));
  FactorGraph flat;
  flat.add_variables(2, 4);
  EXPECT_EQ(BruteForce().solve_map(flat).assignment, (Assignment{0, 0}));
}

TEST(BruteForce, ImpossibleModelsGiveMinusInfinityLogZAndUniformBeliefs) {
  FactorGraph g;
  g.add_variables(2, 2);
  g.add_unary(0, Eigen::ArrayXd::Constant(2, -kInf));
  g.add_unary(1, Eigen::ArrayXd::Zero(2));
  const MarginalResult r = BruteForce().solve_marginals(g);
  EXPECT_EQ(*r.log_z, -kInf);
  for (const auto& b : r.variable_beliefs) EXPECT_TRUE((b == 0.5).all());
  for (const auto& b : r.factor_beliefs) EXPECT_TRUE((b == 0.5).all());
  const MapResult m = BruteForce().solve_map(g);
  EXPECT_EQ(m.energy, kInf);
  EXPECT_EQ(m.assignment, (Assignment{0, 0}));
}

TEST(BruteForce, IsStableForLargeLogPotentials) {
  FactorGraph g;
  g.add_variables(2, 2);
  g.add_unary(0, (Eigen::ArrayXd(2) << 1000.0, 1000.0 + std::log(3.0)).finished());
  g.add_unary(1, (Eigen::ArrayXd(2) << -800.0, -800.0).finished());
  const MarginalResult r = BruteForce().solve_marginals(g);
  EXPECT_NEAR(*r.log_z, 200.0 + std::log(4.0) + std::log(2.0), 1e-12);
  EXPECT_NEAR(r.variable_beliefs[0][1], 0.75, 1e-12);
}

TEST(BruteForce, HardZerosAndEvidenceGiveConditionals) {
  const FactorGraph g = hand_model().clamped({{1, 0}});
  const MarginalResult r = BruteForce().solve_marginals(g);
  // x1 = 0: weights 2 (x0 = 0) and 3 (x0 = 1).
  EXPECT_NEAR(*r.log_z, std::log(5.0), 1e-14);
  EXPECT_NEAR(r.variable_beliefs[0][1], 0.6, 1e-14);
  EXPECT_EQ(r.variable_beliefs[1][1], 0.0);
  EXPECT_EQ(BruteForce().solve_map(g).assignment, (Assignment{1, 0}));
}

TEST(BruteForce, HandlesEmptyAndConstantOnlyModels) {
  FactorGraph g;
  g.add_factor({}, Eigen::ArrayXd::Constant(1, 2.5));
  EXPECT_NEAR(*BruteForce().solve_marginals(g).log_z, 2.5, 1e-15);
  EXPECT_NEAR(BruteForce().solve_map(g).energy, -2.5, 1e-15);
  g.add_variable(1);
  g.add_variable(3);
  const MarginalResult r = BruteForce().solve_marginals(g);
  EXPECT_NEAR(*r.log_z, 2.5 + std::log(3.0), 1e-14);
  EXPECT_EQ(r.variable_beliefs[0][0], 1.0);
}

TEST(BruteForce, RefusesModelsAboveMaxStates) {
  FactorGraph g;
  g.add_variables(11, 2);
  BruteForce::Options o;
  o.max_states = 1024;
  EXPECT_THROW(BruteForce(o).solve_map(g), InferenceError);
  EXPECT_THROW(BruteForce(o).solve_marginals(g), InferenceError);
  FactorGraph big;
  big.add_variables(80, 3);  // 3^80 overflows 64 bits
  EXPECT_THROW(BruteForce().solve_map(big), InferenceError);
  o.max_states = 2048;
  EXPECT_NO_THROW(BruteForce(o).solve_map(g));
}

TEST(BruteForce, ValidatesOptions) {
  BruteForce::Options o;
  o.max_states = 0;
  EXPECT_THROW(o.validate(), OptionsError);
  EXPECT_THROW(BruteForce{o}, OptionsError);
}

TEST(BruteForce, FactorBeliefsCanBeSkipped) {
  BruteForce::Options o;
  o.factor_beliefs = false;
  EXPECT_TRUE(BruteForce(o).solve_marginals(hand_model()).factor_beliefs.empty());
}

}  // namespace
}  // namespace pgm
