#include "pgm/gibbs.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "enumerate.hpp"

namespace pgm {
namespace {

double max_marginal_error(const MarginalResult& r, const testing::Enumeration& exact) {
  double err = 0.0;
  for (std::size_t v = 0; v < exact.marginals.size(); ++v) {
    err = std::max(err, (r.variable_beliefs[v] - exact.marginals[v]).abs().maxCoeff());
  }
  return err;
}

// Tolerance for N samples: five standard errors of a frequency,
// sqrt(p (1 - p) / N_eff) <= sqrt(0.25 / N_eff), allowing the chain an
// integrated autocorrelation time of up to 4 (N_eff >= N / 4).
double tolerance(int n) { return 5.0 * std::sqrt(0.25 * 4.0 / n); }

TEST(Gibbs, MarginalsConvergeToTheExactOnesAsSamplesGrow) {
  std::mt19937 rng(89);
  const FactorGraph g = testing::random_pairwise(9, 3, testing::grid_edges(3, 3), 0.8, rng);
  const auto exact = testing::enumerate(g);
  for (bool rao_blackwell : {true, false}) {
    double previous = 1.0;
    for (int n : {250, 4000, 64000}) {
      Gibbs::Options o;
      o.seed = 12345;
      o.num_samples = n;
      o.rao_blackwell = rao_blackwell;
      const MarginalResult r = Gibbs(o).solve_marginals(g);
      const double err = max_marginal_error(r, exact);
      EXPECT_LE(err, tolerance(n)) << "samples " << n << " rao_blackwell " << rao_blackwell;
      if (n == 64000) {
        EXPECT_LT(err, previous);
      }
      previous = err;
      EXPECT_FALSE(r.log_z.has_value());
      EXPECT_EQ(r.iterations, o.burn_in + n);
    }
  }
}

TEST(Gibbs, FactorBeliefsAreSampleFrequenciesConsistentWithVariableOnes) {
  std::mt19937 rng(97);
  const FactorGraph g = testing::random_pairwise(4, 3, testing::chain_edges(4), 1.0, rng);
  Gibbs::Options o;
  o.rao_blackwell = false;
  o.num_samples = 5000;
  const MarginalResult r = Gibbs(o).solve_marginals(g);
  // Factor 0 is the unary of variable 0: its frequencies are that variable's.
  ASSERT_EQ(r.factor_beliefs.size(), static_cast<std::size_t>(g.num_factors()));
  EXPECT_TRUE(r.factor_beliefs[0].isApprox(r.variable_beliefs[0], 1e-12));
  for (const auto& b : r.factor_beliefs) EXPECT_NEAR(b.sum(), 1.0, 1e-12);
}

TEST(Gibbs, IsReproducibleForAGivenSeed) {
  std::mt19937 rng(101);
  const FactorGraph g = testing::random_pairwise(6, 3, testing::complete_edges(6), 1.0, rng);
  Gibbs::Options o;
  o.num_samples = 300;
  o.seed = 7;
  const MarginalResult a = Gibbs(o).solve_marginals(g);
  const MarginalResult b = Gibbs(o).solve_marginals(g);
  o.seed = 8;
  const MarginalResult c = Gibbs(o).solve_marginals(g);
  bool differs = false;
  for (std::size_t v = 0; v < a.variable_beliefs.size(); ++v) {
    EXPECT_TRUE((a.variable_beliefs[v] == b.variable_beliefs[v]).all());
    differs = differs || !(a.variable_beliefs[v] == c.variable_beliefs[v]).all();
  }
  EXPECT_TRUE(differs);
}

TEST(Gibbs, ReportsTheBestSampleSeenAsMap) {
  std::mt19937 rng(103);
  const FactorGraph g = testing::random_pairwise(8, 2, testing::grid_edges(2, 4), 1.0, rng);
  const auto exact = testing::enumerate(g);
  Gibbs::Options o;
  o.num_samples = 2000;
  const MapResult r = Gibbs(o).solve_map(g);
  EXPECT_NEAR(r.energy, exact.min_energy, 1e-12);
  EXPECT_NEAR(r.energy, g.energy(r.assignment), 1e-12);
  EXPECT_FALSE(r.lower_bound.has_value());
}

TEST(Gibbs, NeverPutsMassOnImpossibleLabels) {
  std::mt19937 rng(107);
  FactorGraph g = testing::random_pairwise(5, 3, testing::chain_edges(5), 1.0, rng);
  Eigen::ArrayXd u = Eigen::ArrayXd::Zero(3);
  u[1] = -std::numeric_limits<double>::infinity();
  g.add_unary(2, u);
  const auto exact = testing::enumerate(g);
  for (bool rao_blackwell : {true, false}) {
    Gibbs::Options o;
    o.num_samples = 4000;
    o.rao_blackwell = rao_blackwell;
    const MarginalResult r = Gibbs(o).solve_marginals(g);
    EXPECT_EQ(r.variable_beliefs[2][1], 0.0);
    EXPECT_LE(max_marginal_error(r, exact), tolerance(4000));
  }
}

TEST(Gibbs, ThinningKeepsEveryKthSweep) {
  std::mt19937 rng(109);
  const FactorGraph g = testing::random_pairwise(3, 2, testing::chain_edges(3), 1.0, rng);
  Gibbs::Options o;
  o.burn_in = 10;
  o.num_samples = 50;
  o.thinning = 3;
  const MarginalResult r = Gibbs(o).solve_marginals(g);
  EXPECT_EQ(r.iterations, 10 + 50 * 3);
  EXPECT_TRUE(r.converged);
}

TEST(Gibbs, ValidatesItsOptions) {
  Gibbs::Options o;
  o.num_samples = 0;
  EXPECT_THROW(Gibbs{o}, OptionsError);
  o = {};
  o.burn_in = -1;
  EXPECT_THROW(Gibbs{o}, OptionsError);
  o = {};
  o.thinning = 0;
  EXPECT_THROW(Gibbs{o}, OptionsError);
}

}  // namespace
}  // namespace pgm
