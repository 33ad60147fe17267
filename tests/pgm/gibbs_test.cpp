#include "pgm/gibbs.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "enumerate.hpp"
#include "gibbs_chain.hpp"

namespace pgm {
namespace {

// Every marginal entry within the tolerance of gibbs_chain.hpp for its
// estimator (five of its standard errors plus the burn-in bias bound).
void expect_within_sampling_error(const MarginalResult& r, const testing::Enumeration& exact,
                                  const std::vector<std::vector<testing::SamplingError>>& errors,
                                  const Gibbs::Options& o) {
  for (std::size_t v = 0; v < exact.marginals.size(); ++v) {
    for (Eigen::Index a = 0; a < exact.marginals[v].size(); ++a) {
      const testing::SamplingError& e = errors[v][static_cast<std::size_t>(a)];
      EXPECT_LE(std::abs(r.variable_beliefs[v][a] - exact.marginals[v][a]), e.tolerance(o.burn_in, o.num_samples))
          << "variable " << v << " label " << a << " samples " << o.num_samples << " tau " << e.tau;
    }
  }
}

TEST(Gibbs, TheChainAnalysisFindsIndependentSweepsWithoutCouplings) {
  // Without couplings every sweep draws a fresh independent state: label
  // counts have variance p (1 - p) and tau = 1, and the conditionals that
  // Rao-Blackwell averages are the exact marginals (variance 0).
  std::mt19937 rng(83);
  const FactorGraph g = testing::random_pairwise(4, 3, {}, 1.5, rng);
  const auto exact = testing::enumerate(g);
  const testing::SweepChain chain(g);
  const auto counts = chain.marginal_errors(false);
  const auto rao_blackwell = chain.marginal_errors(true);
  for (std::size_t v = 0; v < 4; ++v) {
    for (std::size_t a = 0; a < 3; ++a) {
      const double p = exact.marginals[v][static_cast<Eigen::Index>(a)];
      EXPECT_NEAR(counts[v][a].variance, p * (1.0 - p), 1e-12);
      EXPECT_NEAR(counts[v][a].tau, 1.0, 1e-9);
      EXPECT_NEAR(rao_blackwell[v][a].variance, 0.0, 1e-12);
      EXPECT_LT(counts[v][a].bias(100, 1000), 1e-12);
    }
  }
}

TEST(Gibbs, MarginalsAreWithinFiveStandardErrorsOfTheExactOnes) {
  // A loopy attractive Potts model, coupled strongly enough for the chain's
  // autocorrelation to matter: integrated autocorrelation times of 1.9 to 5.7
  // (a bound that assumed independent samples would be 2.4 times too tight).
  // A sampler of the same model with one unary log-potential off by 0.03
  // fails this test at 256000 samples.
  std::mt19937 rng(89);
  const FactorGraph g = testing::random_potts(6, 3, testing::grid_edges(2, 3), 0.5, 2.0, rng);
  const auto exact = testing::enumerate(g);
  const testing::SweepChain chain(g);
  // The analysis rests on pi being stationary for the sweep: pi(P f) = pi(f).
  Eigen::ArrayXXd indicators = Eigen::MatrixXd::Identity(20, chain.num_states()).array();
  chain.apply_sweep(indicators);
  for (int s = 0; s < 20; ++s) {
    ASSERT_NEAR((indicators.row(s).transpose() * chain.stationary()).sum(), chain.stationary()[s], 1e-15);
  }
  for (bool rao_blackwell : {true, false}) {
    Gibbs::Options o;
    o.seed = 12345;
    o.rao_blackwell = rao_blackwell;
    const auto errors = chain.marginal_errors(rao_blackwell);
    for (int n : {1000, 16000, 256000}) {
      o.num_samples = n;
      const MarginalResult r = Gibbs(o).solve_marginals(g);
      SCOPED_TRACE(rao_blackwell ? "rao-blackwellised" : "label counts");
      expect_within_sampling_error(r, exact, errors, o);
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
  const testing::SweepChain chain(g);
  for (bool rao_blackwell : {true, false}) {
    Gibbs::Options o;
    o.num_samples = 4000;
    o.rao_blackwell = rao_blackwell;
    const MarginalResult r = Gibbs(o).solve_marginals(g);
    EXPECT_EQ(r.variable_beliefs[2][1], 0.0);
    SCOPED_TRACE(rao_blackwell ? "rao-blackwellised" : "label counts");
    expect_within_sampling_error(r, exact, chain.marginal_errors(rao_blackwell), o);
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
  EXPECT_EQ(r.stop_reason, StopReason::kCompleted);
  EXPECT_FALSE(r.converged) << "a finished chain is not known to have mixed";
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
