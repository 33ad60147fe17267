#include "pgm/gibbs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "enumerate.hpp"

namespace pgm {
namespace {

// The chain of gibbs.hpp, analysed exactly on a model small enough to list
// its states: sweeps redraw the variables in index order, each from its
// conditional given the others (uniform when every label is ruled out).
// States are numbered with the first variable fastest.
class SweepChain {
 public:
  explicit SweepChain(const FactorGraph& g) : n_(g.num_variables()) {
    stride_.assign(static_cast<std::size_t>(n_) + 1, 1);
    for (int v = 0; v < n_; ++v) stride_[static_cast<std::size_t>(v) + 1] = stride_[static_cast<std::size_t>(v)] * g.cardinality(v);
    conditional_.resize(static_cast<std::size_t>(n_));
    pi_ = Eigen::ArrayXd::Zero(num_states());
    testing::for_each_assignment(g, [&](const Assignment& x) {
      pi_[index(x)] = testing::independent_log_score(g, x);
    });
    pi_ = (pi_ - pi_.maxCoeff()).exp();
    pi_ /= pi_.sum();
    for (int u = 0; u < n_; ++u) {
      const int k = g.cardinality(u);
      auto& c = conditional_[static_cast<std::size_t>(u)];
      c = Eigen::ArrayXXd::Zero(k, num_states());
      testing::for_each_assignment(g, [&](const Assignment& x) {
        Assignment y = x;
        Eigen::ArrayXd logit(k);
        for (int a = 0; a < k; ++a) {
          y[static_cast<std::size_t>(u)] = a;
          logit[a] = local_log_score(g, y, u);
        }
        const double top = logit.maxCoeff();
        const Eigen::ArrayXd e = top == -std::numeric_limits<double>::infinity()
                                     ? Eigen::ArrayXd::Ones(k)
                                     : Eigen::ArrayXd((logit - top).exp());
        c.col(index(x)) = e / e.sum();
      });
    }
  }

  int num_states() const { return stride_.back(); }
  /// Exact probability of each state.
  const Eigen::ArrayXd& stationary() const { return pi_; }
  /// p(x_u = a | the other labels of state s).
  double conditional(int u, int s, int a) const { return conditional_[static_cast<std::size_t>(u)](a, s); }
  int label(int s, int v) const {
    return (s / stride_[static_cast<std::size_t>(v)]) % (stride_[static_cast<std::size_t>(v) + 1] / stride_[static_cast<std::size_t>(v)]);
  }

  /// f <- E[f(state after the sweep's updates first, ..., n-1, 0, ..., first-1) | state].
  void apply_sweep(int first, Eigen::ArrayXd& f) const {
    for (int step = n_ - 1; step >= 0; --step) apply_site((first + step) % n_, f);
  }

 private:
  // Sum of the log-potentials of u's factors at x.
  static double local_log_score(const FactorGraph& g, const Assignment& x, int u) {
    double s = 0.0;
    for (const Factor& f : g.factors()) {
      if (std::find(f.scope().begin(), f.scope().end(), u) == f.scope().end()) continue;
      std::size_t i = 0;
      std::size_t stride = 1;
      for (std::size_t p = 0; p < f.scope().size(); ++p) {
        i += stride * static_cast<std::size_t>(x[static_cast<std::size_t>(f.scope()[p])]);
        stride *= static_cast<std::size_t>(f.cardinalities()[p]);
      }
      s += f.log_table()[static_cast<Eigen::Index>(i)];
    }
    return s;
  }
  int index(const Assignment& x) const {
    int s = 0;
    for (int v = 0; v < n_; ++v) s += x[static_cast<std::size_t>(v)] * stride_[static_cast<std::size_t>(v)];
    return s;
  }
  // f <- E[f(state after redrawing u) | state].
  void apply_site(int u, Eigen::ArrayXd& f) const {
    const auto& c = conditional_[static_cast<std::size_t>(u)];
    const int step = stride_[static_cast<std::size_t>(u)];
    Eigen::ArrayXd out(f.size());
    for (int s = 0; s < num_states(); ++s) {
      const int base = s - label(s, u) * step;
      double e = 0.0;
      for (int a = 0; a < c.rows(); ++a) e += c(a, s) * f[base + a * step];
      out[s] = e;
    }
    f = std::move(out);
  }

  int n_;
  std::vector<int> stride_;
  std::vector<Eigen::ArrayXXd> conditional_;  // per variable: label x state
  Eigen::ArrayXd pi_;
};

// Sampling error of the average of f over the N sweeps after B burn-in sweeps
// of a chain P (SweepChain::apply_sweep from `first`) whose stationary
// distribution is pi, from a start distribution mu:
//  - the asymptotic variance sigma^2 = Var_pi(f) + 2 sum_{k>=1} Cov_pi(f(X_0), f(X_k))
//    = pi(g0^2) + 2 sum_{k>=1} pi(g0 * g_k), g_k = P^k (f - pi(f)), so the
//    standard error of the average is sigma / sqrt(N) up to a relative
//    O(tau / N) (the integrated autocorrelation time tau is sigma^2 / Var_pi(f));
//  - the burn-in bias |E[f(X_t)] - pi(f)| = |mu (P^t g0)| <= max |g_B| for
//    every t >= B, since a stochastic matrix never raises the largest entry.
struct SamplingError {
  double variance = 0.0;  // sigma^2
  double bias = 0.0;      // bound on the bias of every term of the average
  double tau = 0.0;       // integrated autocorrelation time
  double tolerance(int n) const {
    // Five standard errors: |error| above it has probability below 6e-7 for
    // a normal error, and the seeds are fixed, so the test is deterministic.
    return 5.0 * std::sqrt(variance / n) + bias;
  }
};

SamplingError sampling_error(const SweepChain& chain, int first, const Eigen::ArrayXd& f, int burn_in) {
  const Eigen::ArrayXd& pi = chain.stationary();
  const Eigen::ArrayXd g0 = f - (pi * f).sum();
  SamplingError e;
  const double var = (pi * g0 * g0).sum();
  e.variance = var;
  Eigen::ArrayXd g = g0;
  bool mixed = false;
  for (int k = 1; k <= 100000 && !mixed; ++k) {
    chain.apply_sweep(first, g);
    e.variance += 2.0 * (pi * g0 * g).sum();
    if (k == burn_in) e.bias = g.abs().maxCoeff();
    mixed = k >= burn_in && g.abs().maxCoeff() < 1e-15;
  }
  EXPECT_TRUE(mixed) << "the autocovariance sum was cut off";
  e.tau = var > 0.0 ? e.variance / var : 1.0;
  return e;
}

// The sampling error of each marginal estimate of Gibbs with `rao_blackwell`:
// label counts of the state at the end of a sweep, or the average of the
// conditional p(x_v = a | rest) met just before v is redrawn (that state,
// sweep after sweep, is the chain of the sweep that starts at v).
std::vector<std::vector<SamplingError>> marginal_errors(const FactorGraph& g, const SweepChain& chain,
                                                        bool rao_blackwell, int burn_in) {
  std::vector<std::vector<SamplingError>> out(static_cast<std::size_t>(g.num_variables()));
  for (int v = 0; v < g.num_variables(); ++v) {
    for (int a = 0; a < g.cardinality(v); ++a) {
      Eigen::ArrayXd f(chain.num_states());
      for (int s = 0; s < chain.num_states(); ++s) {
        f[s] = rao_blackwell ? chain.conditional(v, s, a) : (chain.label(s, v) == a ? 1.0 : 0.0);
      }
      out[static_cast<std::size_t>(v)].push_back(sampling_error(chain, rao_blackwell ? v : 0, f, burn_in));
    }
  }
  return out;
}

// Every marginal entry within its tolerance for N samples.
void expect_within_sampling_error(const MarginalResult& r, const testing::Enumeration& exact,
                                  const std::vector<std::vector<SamplingError>>& errors, int n) {
  for (std::size_t v = 0; v < exact.marginals.size(); ++v) {
    for (Eigen::Index a = 0; a < exact.marginals[v].size(); ++a) {
      const SamplingError& e = errors[v][static_cast<std::size_t>(a)];
      EXPECT_LE(std::abs(r.variable_beliefs[v][a] - exact.marginals[v][a]), e.tolerance(n))
          << "variable " << v << " label " << a << " samples " << n << " tau " << e.tau;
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
  const SweepChain chain(g);
  // The analysis rests on pi being stationary for the sweep: pi(P f) = pi(f).
  for (int s = 0; s < chain.num_states(); s += 37) {
    Eigen::ArrayXd f = Eigen::ArrayXd::Zero(chain.num_states());
    f[s] = 1.0;
    chain.apply_sweep(0, f);
    ASSERT_NEAR((chain.stationary() * f).sum(), chain.stationary()[s], 1e-15);
  }
  for (bool rao_blackwell : {true, false}) {
    Gibbs::Options o;
    o.seed = 12345;
    const auto errors = marginal_errors(g, chain, rao_blackwell, o.burn_in);
    for (int n : {1000, 16000, 256000}) {
      o.num_samples = n;
      o.rao_blackwell = rao_blackwell;
      const MarginalResult r = Gibbs(o).solve_marginals(g);
      SCOPED_TRACE(rao_blackwell ? "rao-blackwellised" : "label counts");
      expect_within_sampling_error(r, exact, errors, n);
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
  const SweepChain chain(g);
  for (bool rao_blackwell : {true, false}) {
    Gibbs::Options o;
    o.num_samples = 4000;
    o.rao_blackwell = rao_blackwell;
    const MarginalResult r = Gibbs(o).solve_marginals(g);
    EXPECT_EQ(r.variable_beliefs[2][1], 0.0);
    SCOPED_TRACE(rao_blackwell ? "rao-blackwellised" : "label counts");
    expect_within_sampling_error(r, exact, marginal_errors(g, chain, rao_blackwell, o.burn_in), o.num_samples);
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
