#pragma once
// The Markov chain of pgm::Gibbs (gibbs.hpp), analysed exactly on a model
// small enough to list its states, so that the tests hold Gibbs estimates to
// the sampler's own standard errors rather than to an assumed
// autocorrelation. Independent of the library's solvers: only the factor
// tables are read.
//
// A sweep redraws the variables in index order, each from its conditional
// given the others (uniform when every label is ruled out). On functions of
// the state, site update u acts as the conditional expectation
//   (K_u f)(x) = sum_a p(x_u = a | x_-u) f(x with x_u = a),
// an orthogonal projection in L2(pi) (self-adjoint and idempotent), and a
// sweep as P = K_0 K_1 ... K_{n-1}: (P f)(x) = E[f(X_1) | X_0 = x].

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "enumerate.hpp"
#include "pgm/factor_graph.hpp"

namespace pgm::testing {

/// Sampling error of a Gibbs estimate that averages f(Y_t) over the terms
/// t = B + 1, ..., B + N after B burn-in sweeps.
struct SamplingError {
  /// Asymptotic variance sigma^2 = Var_pi(f) + 2 sum_{k>=1} Cov_pi(f(Y_0), f(Y_k))
  /// of the chain Y the estimate averages over: its standard error is
  /// sigma / sqrt(N), up to a relative O(tau / N).
  double variance = 0.0;
  /// Integrated autocorrelation time sigma^2 / Var_pi(f) (1 for a constant f).
  double tau = 1.0;
  /// decay[t] bounds the bias of term t from any start, |E f(Y_t) - pi(f)|
  /// <= max_x |(Q^t (f - pi f))(x)| for the chain's kernel Q (t >= 1; decay[0]
  /// unused). It never grows with t (a stochastic matrix never raises the
  /// largest entry), so the last entry bounds every later term.
  std::vector<double> decay;

  /// Bound on the bias of the average of terms B + 1 ... B + N.
  double bias(int burn_in, int num_samples) const {
    double sum = 0.0;
    for (int t = burn_in + 1; t <= burn_in + num_samples; ++t) {
      sum += decay[std::min(static_cast<std::size_t>(t), decay.size() - 1)];
    }
    return sum / num_samples;
  }
  /// Five standard errors, plus the bias bound, plus the round-off of
  /// summing N terms of at most 1 (N epsilon). A normal error exceeds five
  /// standard errors with probability 5.7e-7; the seeds of the tests are
  /// fixed, so they are deterministic.
  double tolerance(int burn_in, int num_samples) const {
    return 5.0 * std::sqrt(variance / num_samples) + bias(burn_in, num_samples) +
           num_samples * std::numeric_limits<double>::epsilon();
  }
};

class SweepChain {
 public:
  explicit SweepChain(const FactorGraph& g) : n_(g.num_variables()), k_(g.cardinalities()) {
    stride_.assign(static_cast<std::size_t>(n_) + 1, 1);
    for (int v = 0; v < n_; ++v) stride_[at(v) + 1] = stride_[at(v)] * k_[at(v)];
    pi_ = Eigen::ArrayXd::Zero(num_states());
    for_each_assignment(g, [&](const Assignment& x) { pi_[index(x)] = independent_log_score(g, x); });
    pi_ = (pi_ - pi_.maxCoeff()).exp();
    pi_ /= pi_.sum();
    conditional_.resize(at(n_));
    for (int u = 0; u < n_; ++u) {
      const int k = k_[at(u)];
      auto& c = conditional_[at(u)];
      c = Eigen::ArrayXXd::Zero(k, num_states());
      for_each_assignment(g, [&](const Assignment& x) {
        Assignment y = x;
        Eigen::ArrayXd logit(k);
        for (int a = 0; a < k; ++a) {
          y[at(u)] = a;
          logit[a] = local_log_score(g, y, u);
        }
        const double top = logit.maxCoeff();
        const Eigen::ArrayXd e = top == -std::numeric_limits<double>::infinity()
                                     ? Eigen::ArrayXd(Eigen::ArrayXd::Ones(k))
                                     : Eigen::ArrayXd((logit - top).exp());
        c.col(index(x)) = e / e.sum();
      });
    }
  }

  int num_states() const { return stride_.back(); }
  /// Exact probability of each state; states are numbered first variable fastest.
  const Eigen::ArrayXd& stationary() const { return pi_; }
  int label(int s, int v) const { return (s / stride_[at(v)]) % k_[at(v)]; }

  /// F <- K_u F, for functions of the state stored one per row of F. K_u F
  /// is constant on each fibre {x : x_-u fixed}: one weighted sum per fibre.
  void apply_site(int u, Eigen::ArrayXXd& f) const {
    const auto& c = conditional_[at(u)];
    const int k = k_[at(u)];
    const int step = stride_[at(u)];
    const auto m = static_cast<std::size_t>(f.rows());
    std::vector<double> sum(m);
    for (int s = 0; s < num_states(); ++s) {
      if (label(s, u) != 0) continue;
      const double* f0 = f.col(s).data();
      for (std::size_t r = 0; r < m; ++r) sum[r] = c(0, s) * f0[r];
      for (int a = 1; a < k; ++a) {
        const double* fa = f.col(s + a * step).data();
        for (std::size_t r = 0; r < m; ++r) sum[r] += c(a, s) * fa[r];
      }
      for (int a = 0; a < k; ++a) std::copy(sum.begin(), sum.end(), f.col(s + a * step).data());
    }
  }
  /// F <- P F.
  void apply_sweep(Eigen::ArrayXXd& f) const {
    for (int u = n_ - 1; u >= 0; --u) apply_site(u, f);
  }

  /// The sampling error of every marginal estimate of Gibbs, [v][a].
  ///  - Label counts average the indicator e = 1[x_v = a] over the states at
  ///    the end of sweeps t: Cov_k = <e, P^k e>_pi, bias of term t from P^t e.
  ///  - Rao-Blackwell averages h = p(x_v = a | x_-v) = K_v e over the states
  ///    Y_t met just before v is redrawn in sweep t. Y moves by P_v = B_v A_v,
  ///    A_v = K_0 ... K_{v-1}, B_v = K_v ... K_{n-1}, so P_v^k =
  ///    B_v P^{k-1} A_v: Cov_k = <B_v* h, P^{k-1} A_v h>_pi with B_v* =
  ///    K_{n-1} ... K_v, and term t (distributed as mu P^{t-1} A_v) has bias
  ///    mu P^{t-1} (A_v h).
  /// (All functions centred.) The sums run until every remaining term is below
  /// 1e-10, which leaves sigma^2 exact to far below the tolerances.
  std::vector<std::vector<SamplingError>> marginal_errors(bool rao_blackwell) const {
    std::vector<std::pair<int, int>> rows;  // (v, a) of each row
    for (int v = 0; v < n_; ++v) {
      for (int a = 0; a < k_[at(v)]; ++a) rows.emplace_back(v, a);
    }
    const auto m = static_cast<Eigen::Index>(rows.size());
    Eigen::ArrayXXd f(m, num_states());
    for (Eigen::Index r = 0; r < m; ++r) {
      for (int s = 0; s < num_states(); ++s) f(r, s) = label(s, rows[at(r)].first) == rows[at(r)].second ? 1.0 : 0.0;
    }
    f.colwise() -= (f.rowwise() * pi_.transpose()).rowwise().sum();
    Eigen::ArrayXXd left = f;   // powers of P act on it
    Eigen::ArrayXXd right = f;  // and are paired with it
    if (rao_blackwell) {
      Eigen::Index first = 0;
      for (int v = 0; v < n_; ++v) {
        const Eigen::Index count = k_[at(v)];
        Eigen::ArrayXXd h = f.middleRows(first, count);
        apply_site(v, h);
        f.middleRows(first, count) = h;
        Eigen::ArrayXXd l = h;
        for (int u = v - 1; u >= 0; --u) apply_site(u, l);
        left.middleRows(first, count) = l;
        Eigen::ArrayXXd r = h;
        for (int u = v + 1; u < n_; ++u) apply_site(u, r);
        right.middleRows(first, count) = r;
        first += count;
      }
    }
    const Eigen::ArrayXd var = ((f * f).matrix() * pi_.matrix()).array();
    Eigen::ArrayXd variance = var;
    std::vector<std::vector<double>> decay(at(m), std::vector<double>(1, 0.0));
    Eigen::ArrayXXd g = left;
    if (!rao_blackwell) apply_sweep(g);
    for (int t = 1; t <= 1000000; ++t) {
      variance += 2.0 * ((right * g).matrix() * pi_.matrix()).array();
      const Eigen::ArrayXd sup = g.abs().rowwise().maxCoeff();
      for (Eigen::Index r = 0; r < m; ++r) decay[at(r)].push_back(sup[r]);
      if (sup.maxCoeff() < 1e-10) break;
      apply_sweep(g);
    }
    std::vector<std::vector<SamplingError>> out(at(n_));
    for (Eigen::Index r = 0; r < m; ++r) {
      SamplingError e;
      e.variance = variance[r];
      e.tau = var[r] > 1e-14 ? variance[r] / var[r] : 1.0;
      e.decay = std::move(decay[at(r)]);
      out[at(rows[at(r)].first)].push_back(std::move(e));
    }
    return out;
  }

 private:
  static std::size_t at(Eigen::Index i) { return static_cast<std::size_t>(i); }
  // Sum of the log-potentials of u's factors at x.
  static double local_log_score(const FactorGraph& g, const Assignment& x, int u) {
    double s = 0.0;
    for (const Factor& f : g.factors()) {
      if (std::find(f.scope().begin(), f.scope().end(), u) == f.scope().end()) continue;
      std::size_t i = 0;
      std::size_t stride = 1;
      for (std::size_t p = 0; p < f.scope().size(); ++p) {
        i += stride * static_cast<std::size_t>(x[at(f.scope()[p])]);
        stride *= static_cast<std::size_t>(f.cardinalities()[p]);
      }
      s += f.log_table()[static_cast<Eigen::Index>(i)];
    }
    return s;
  }
  int index(const Assignment& x) const {
    int s = 0;
    for (int v = 0; v < n_; ++v) s += x[at(v)] * stride_[at(v)];
    return s;
  }

  int n_;
  std::vector<int> k_;
  std::vector<int> stride_;
  std::vector<Eigen::ArrayXXd> conditional_;  // per variable: label x state
  Eigen::ArrayXd pi_;
};

}  // namespace pgm::testing
