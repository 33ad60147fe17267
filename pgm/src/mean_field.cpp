#include "pgm/mean_field.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace pgm {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// Adds to `out[a]` the expectation of f's log-potential over the other scope
// variables under q, with variable at `position` fixed to a. Entries of zero
// weight are skipped, so 0 * (-inf) never arises.
void expected_log_potential(const Factor& f, int position, const std::vector<Eigen::ArrayXd>& q,
                            std::vector<double>& out) {
  const auto& t = f.log_table();
  const int k = f.cardinalities()[static_cast<std::size_t>(position)];
  if (f.arity() == 1) {
    for (int a = 0; a < k; ++a) out[static_cast<std::size_t>(a)] += t[a];
    return;
  }
  if (f.arity() == 2) {
    const int other = 1 - position;
    const auto& qo = q[static_cast<std::size_t>(f.scope()[static_cast<std::size_t>(other)])];
    const std::size_t sv = f.stride(position);
    const std::size_t so = f.stride(other);
    for (int a = 0; a < k; ++a) {
      double s = 0.0;
      for (Eigen::Index b = 0; b < qo.size(); ++b) {
        if (qo[b] > 0.0) s += qo[b] * t[static_cast<Eigen::Index>(sv * static_cast<std::size_t>(a) + so * static_cast<std::size_t>(b))];
      }
      out[static_cast<std::size_t>(a)] += s;
    }
    return;
  }
  std::vector<double> acc(static_cast<std::size_t>(k), 0.0);
  for (std::size_t idx = 0; idx < f.size(); ++idx) {
    const std::vector<int> labels = f.labels_of(idx);
    double w = 1.0;
    for (int p = 0; p < f.arity() && w > 0.0; ++p) {
      if (p != position) w *= q[static_cast<std::size_t>(f.scope()[static_cast<std::size_t>(p)])][labels[static_cast<std::size_t>(p)]];
    }
    if (w > 0.0) acc[static_cast<std::size_t>(labels[static_cast<std::size_t>(position)])] += w * t[static_cast<Eigen::Index>(idx)];
  }
  for (int a = 0; a < k; ++a) out[static_cast<std::size_t>(a)] += acc[static_cast<std::size_t>(a)];
}

// E_q[log psi_f] and the belief of f under the factorised q.
double factor_expectation(const Factor& f, const std::vector<Eigen::ArrayXd>& q, Eigen::ArrayXd& belief) {
  belief.resize(static_cast<Eigen::Index>(f.size()));
  double s = 0.0;
  for (std::size_t idx = 0; idx < f.size(); ++idx) {
    const std::vector<int> labels = f.labels_of(idx);
    double w = 1.0;
    for (int p = 0; p < f.arity(); ++p) {
      w *= q[static_cast<std::size_t>(f.scope()[static_cast<std::size_t>(p)])][labels[static_cast<std::size_t>(p)]];
    }
    belief[static_cast<Eigen::Index>(idx)] = w;
    if (w > 0.0) s += w * f.log_table()[static_cast<Eigen::Index>(idx)];
  }
  return s;
}

struct Fit {
  RunStats stats;
  std::vector<Eigen::ArrayXd> q;
};

Fit fit(const FactorGraph& graph, const MeanField::Options& o) {
  const auto start = std::chrono::steady_clock::now();
  const int n = graph.num_variables();
  Fit fit;
  fit.q.resize(static_cast<std::size_t>(n));
  const auto k_max = static_cast<std::size_t>(std::max(1, graph.max_cardinality()));
  std::vector<double> logit(k_max);

  auto set_softmax = [&](Eigen::ArrayXd& qv, int k) {
    const double top = *std::max_element(logit.begin(), logit.begin() + k);
    if (top == kNegInf) return false;
    double sum = 0.0;
    for (int a = 0; a < k; ++a) {
      logit[static_cast<std::size_t>(a)] = std::exp(logit[static_cast<std::size_t>(a)] - top);
      sum += logit[static_cast<std::size_t>(a)];
    }
    for (int a = 0; a < k; ++a) qv[a] = logit[static_cast<std::size_t>(a)] / sum;
    return true;
  };

  for (int v = 0; v < n; ++v) {
    const int k = graph.cardinality(v);
    auto& qv = fit.q[static_cast<std::size_t>(v)];
    qv = Eigen::ArrayXd::Constant(k, 1.0 / k);
    if (o.init == MeanField::Init::kUnary) {
      std::fill(logit.begin(), logit.begin() + k, 0.0);
      for (const FactorSlot& slot : graph.factors_of(v)) {
        const Factor& f = graph.factor(slot.factor);
        if (f.arity() == 1) expected_log_potential(f, 0, fit.q, logit);
      }
      set_softmax(qv, k);
    }
  }

  Eigen::ArrayXd old;
  for (int iter = 1; iter <= o.max_iterations; ++iter) {
    double change = 0.0;
    for (int v = 0; v < n; ++v) {
      const int k = graph.cardinality(v);
      auto& qv = fit.q[static_cast<std::size_t>(v)];
      std::fill(logit.begin(), logit.begin() + k, 0.0);
      for (const FactorSlot& slot : graph.factors_of(v)) {
        expected_log_potential(graph.factor(slot.factor), slot.position, fit.q, logit);
      }
      old = qv;
      if (!set_softmax(qv, k)) continue;
      if (o.damping > 0.0) qv = (1.0 - o.damping) * qv + o.damping * old;
      change = std::max(change, (qv - old).abs().maxCoeff());
    }
    fit.stats.iterations = iter;
    fit.stats.last_change = change;
    if (change <= o.tolerance) {
      fit.stats.converged = true;
      break;
    }
    if (o.callback && !o.callback({iter, change, std::numeric_limits<double>::quiet_NaN()})) break;
  }
  fit.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return fit;
}

}  // namespace

std::string to_string(MeanField::Init init) {
  return init == MeanField::Init::kUniform ? "uniform" : "unary";
}

MeanField::Init parse_mean_field_init(std::string_view name) {
  if (name == "unary") return MeanField::Init::kUnary;
  if (name == "uniform") return MeanField::Init::kUniform;
  throw OptionsError("init: expected 'unary' or 'uniform', got '" + std::string(name) + "'");
}

void MeanField::Options::validate() const {
  if (max_iterations < 1) {
    throw OptionsError("mean-field: max_iterations must be at least 1, got " + std::to_string(max_iterations));
  }
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    throw OptionsError("mean-field: tolerance must be a finite number >= 0, got " + std::to_string(tolerance));
  }
  if (!(damping >= 0.0 && damping < 1.0)) {
    throw OptionsError("mean-field: damping must be in [0, 1), got " + std::to_string(damping));
  }
}

MeanField::MeanField(Options options) : options_(std::move(options)) { options_.validate(); }

MapResult MeanField::solve_map(const FactorGraph& graph) const {
  Fit f = fit(graph, options_);
  MapResult r;
  static_cast<RunStats&>(r) = f.stats;
  r.assignment.resize(f.q.size());
  for (std::size_t v = 0; v < f.q.size(); ++v) {
    Eigen::Index best = 0;
    f.q[v].maxCoeff(&best);
    r.assignment[v] = static_cast<int>(best);
  }
  r.energy = graph.energy(r.assignment);
  return r;
}

MarginalResult MeanField::solve_marginals(const FactorGraph& graph) const {
  const auto start = std::chrono::steady_clock::now();
  Fit f = fit(graph, options_);
  MarginalResult r;
  static_cast<RunStats&>(r) = f.stats;
  double elbo = 0.0;
  r.factor_beliefs.resize(static_cast<std::size_t>(graph.num_factors()));
  for (int k = 0; k < graph.num_factors(); ++k) {
    elbo += factor_expectation(graph.factor(k), f.q, r.factor_beliefs[static_cast<std::size_t>(k)]);
  }
  for (const auto& qv : f.q) {
    for (Eigen::Index a = 0; a < qv.size(); ++a) {
      if (qv[a] > 0.0) elbo -= qv[a] * std::log(qv[a]);
    }
  }
  r.log_z = elbo;
  r.variable_beliefs = std::move(f.q);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace pgm
