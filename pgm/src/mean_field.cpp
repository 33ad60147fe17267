#include "pgm/mean_field.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "detail/label_domains.hpp"
#include "detail/workspace.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// The labels of entry `index` of f's table (first scope variable fastest).
void labels_of(const Factor& f, std::size_t index, std::vector<int>& labels) {
  labels.resize(static_cast<std::size_t>(f.arity()));
  for (std::size_t p = 0; p < labels.size(); ++p) {
    const auto k = static_cast<std::size_t>(f.cardinalities()[p]);
    labels[p] = static_cast<int>(index % k);
    index /= k;
  }
}

}  // namespace

// Everything a solve allocates besides its result, kept by MeanField::Workspace.
struct detail::MeanFieldBuffers {
  std::vector<Eigen::ArrayXd> q;
  std::vector<double> logit, old, acc;
  std::vector<int> labels;
};

template class SolverWorkspace<detail::MeanFieldBuffers>;

namespace {

using Buffers = detail::MeanFieldBuffers;

// Adds to `out[a]` the expectation of f's log-potential over the other scope
// variables under q, with variable at `position` fixed to a. Entries of zero
// weight are skipped, so 0 * (-inf) never arises.
void expected_log_potential(const Factor& f, int position, const std::vector<Eigen::ArrayXd>& q,
                            std::vector<double>& out, Buffers& b) {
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
        if (qo[b] > 0.0)
          s +=
              qo[b] * t[static_cast<Eigen::Index>(sv * static_cast<std::size_t>(a) + so * static_cast<std::size_t>(b))];
      }
      out[static_cast<std::size_t>(a)] += s;
    }
    return;
  }
  std::vector<double>& acc = b.acc;
  acc.assign(static_cast<std::size_t>(k), 0.0);
  std::vector<int>& labels = b.labels;
  for (std::size_t idx = 0; idx < f.size(); ++idx) {
    labels_of(f, idx, labels);
    double w = 1.0;
    for (int p = 0; p < f.arity() && w > 0.0; ++p) {
      if (p != position)
        w *= q[static_cast<std::size_t>(f.scope()[static_cast<std::size_t>(p)])][labels[static_cast<std::size_t>(p)]];
    }
    if (w > 0.0)
      acc[static_cast<std::size_t>(labels[static_cast<std::size_t>(position)])] +=
          w * t[static_cast<Eigen::Index>(idx)];
  }
  for (int a = 0; a < k; ++a) out[static_cast<std::size_t>(a)] += acc[static_cast<std::size_t>(a)];
}

// E_q[log psi_f] and, when `belief` is given, the belief of f under the
// factorised q (f.size() entries).
double factor_expectation(const Factor& f, const std::vector<Eigen::ArrayXd>& q, double* belief, Buffers& b) {
  double s = 0.0;
  std::vector<int>& labels = b.labels;
  for (std::size_t idx = 0; idx < f.size(); ++idx) {
    labels_of(f, idx, labels);
    double w = 1.0;
    for (int p = 0; p < f.arity(); ++p) {
      w *= q[static_cast<std::size_t>(f.scope()[static_cast<std::size_t>(p)])][labels[static_cast<std::size_t>(p)]];
    }
    if (belief) belief[idx] = w;
    if (w > 0.0) s += w * f.log_table()[static_cast<Eigen::Index>(idx)];
  }
  return s;
}

struct Fit {
  int iterations = 0;                               // sweeps of this fit
  double last_change = 0.0;                         // change of its last sweep
  StopReason reason = StopReason::kIterationLimit;  // how it ended, when the monitor did not end it
  double elbo = 0.0;                                // L(q), set by best_fit
};

// Coordinate ascent on q, from q as given (`given`) or from the start of
// o.init, reporting its sweeps to `monitor` as numbers after `done` (the
// sweeps of an earlier fit). A sweep in which some variable had every label
// ruled out by its neighbours does not count as converged (kStalled).
Fit fit(const FactorGraph& graph, const MeanField::Options& o, std::vector<Eigen::ArrayXd>& q, bool given, Buffers& b,
        RunMonitor& monitor, int done) {
  const int n = graph.num_variables();
  Fit fit;
  const auto k_max = static_cast<std::size_t>(std::max(1, graph.max_cardinality()));
  std::vector<double>& logit = b.logit;
  logit.resize(k_max);
  if (!given) q.resize(static_cast<std::size_t>(n));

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

  for (int v = 0; v < n && !given; ++v) {
    const int k = graph.cardinality(v);
    auto& qv = q[static_cast<std::size_t>(v)];
    qv = Eigen::ArrayXd::Constant(k, 1.0 / k);
    if (o.init == MeanField::Init::kUnary) {
      std::fill(logit.begin(), logit.begin() + k, 0.0);
      for (const FactorSlot& slot : graph.factors_of(v)) {
        const Factor& f = graph.factor(slot.factor);
        if (f.arity() == 1) expected_log_potential(f, 0, q, logit, b);
      }
      set_softmax(qv, k);
    }
  }

  b.old.resize(k_max);
  for (int iter = 1; iter <= o.max_iterations; ++iter) {
    double change = 0.0;
    bool stuck = false;
    for (int v = 0; v < n; ++v) {
      const int k = graph.cardinality(v);
      auto& qv = q[static_cast<std::size_t>(v)];
      std::fill(logit.begin(), logit.begin() + k, 0.0);
      for (const FactorSlot& slot : graph.factors_of(v)) {
        expected_log_potential(graph.factor(slot.factor), slot.position, q, logit, b);
      }
      Eigen::Map<Eigen::ArrayXd> old(b.old.data(), k);
      old = qv;
      if (!set_softmax(qv, k)) {
        stuck = true;
        continue;
      }
      if (o.damping > 0.0) qv = (1.0 - o.damping) * qv + o.damping * old;
      change = std::max(change, (qv - old).abs().maxCoeff());
    }
    fit.iterations = iter;
    fit.last_change = change;
    const bool still = change <= o.tolerance;
    if (still) fit.reason = stuck ? StopReason::kStalled : StopReason::kConverged;
    if (!monitor.iteration({done + iter, change, std::numeric_limits<double>::quiet_NaN()}, still)) break;
  }
  return fit;
}

// L(q) (the bound on log Z) and, when `beliefs` is given, the factor beliefs.
double evidence_lower_bound(const FactorGraph& graph, const std::vector<Eigen::ArrayXd>& q,
                            std::vector<Eigen::ArrayXd>* beliefs, Buffers& b) {
  double elbo = 0.0;
  if (beliefs) beliefs->resize(static_cast<std::size_t>(graph.num_factors()));
  for (int k = 0; k < graph.num_factors(); ++k) {
    double* belief = nullptr;
    if (beliefs) {
      auto& out = (*beliefs)[static_cast<std::size_t>(k)];
      out.resize(static_cast<Eigen::Index>(graph.factor(k).size()));
      belief = out.data();
    }
    elbo += factor_expectation(graph.factor(k), q, belief, b);
  }
  for (const auto& qv : q) {
    for (Eigen::Index a = 0; a < qv.size(); ++a) {
      if (qv[a] > 0.0) elbo -= qv[a] * std::log(qv[a]);
    }
  }
  return elbo;
}

// The fit of o.init, q in b.q; when its q puts mass on a zero potential
// (L = -inf), a second fit from a point mass on a labelling of non-zero
// probability (found by search with propagation of the zeros, unary
// log-potentials as the preference), which keeps L finite throughout. When
// neither is finite the run failed: converged = false (StopReason::kFailed)
// and L = -inf. Fills `stats` through `monitor`; no restart once the monitor
// ended the run.
double best_fit(const FactorGraph& graph, const MeanField::Options& o, Buffers& b, RunStats& stats) {
  RunMonitor monitor(o.callback, o.max_seconds);
  Fit f = fit(graph, o, b.q, false, b, monitor, 0);
  f.elbo = evidence_lower_bound(graph, b.q, nullptr, b);
  if (f.elbo == kNegInf && !monitor.interrupted()) {
    detail::LabelDomains domains(graph);
    const int n = graph.num_variables();
    const std::vector<int> order = detail::breadth_first_order(n, [&](int v, auto&& visit) {
      for (const FactorSlot& fs : graph.factors_of(v)) {
        for (VarIndex u : graph.factor(fs.factor).scope()) visit(u);
      }
    });
    const auto unary = [&](int v, const Assignment&, double* s) {
      std::fill_n(s, graph.cardinality(v), 0.0);
      for (const FactorSlot& fs : graph.factors_of(v)) {
        const Factor& fac = graph.factor(fs.factor);
        if (fac.arity() != 1) continue;
        for (int a = 0; a < graph.cardinality(v); ++a) s[a] += fac.log_table()[a];
      }
    };
    const detail::SearchedLabelling start_labels = detail::search_labelling(
        order, graph.cardinalities(), graph.max_cardinality(), domains, unary, detail::search_budget(n));
    if (start_labels.consistent) {
      std::vector<Eigen::ArrayXd> q0(static_cast<std::size_t>(n));
      for (int v = 0; v < n; ++v) {
        q0[static_cast<std::size_t>(v)] = Eigen::ArrayXd::Zero(graph.cardinality(v));
        q0[static_cast<std::size_t>(v)][start_labels.labels[static_cast<std::size_t>(v)]] = 1.0;
      }
      Fit g = fit(graph, o, q0, true, b, monitor, f.iterations);
      g.elbo = evidence_lower_bound(graph, q0, nullptr, b);
      if (g.elbo > f.elbo) {
        g.iterations += f.iterations;
        f = g;
        b.q.swap(q0);
      }
    }
  }
  monitor.finish(stats, f.elbo == kNegInf ? StopReason::kFailed : f.reason);
  // The counts of the fit kept (a second fit adds its sweeps to the first's).
  stats.iterations = f.iterations;
  stats.last_change = f.last_change;
  return f.elbo;
}

constexpr EnumName<MeanField::Init> kInitNames[] = {{MeanField::Init::kUnary, "unary"},
                                                    {MeanField::Init::kUniform, "uniform"}};

}  // namespace

std::string to_string(MeanField::Init init) { return std::string(name_of(kInitNames, init, "unary")); }

MeanField::Init parse_mean_field_init(std::string_view name) {
  return parse_name<OptionsError>(kInitNames, name, "init", kExpectedGotMessage);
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
  validate_max_seconds(max_seconds, "mean-field: ");
}

MeanField::MeanField(Options options) : options_(std::move(options)) { options_.validate(); }

MapResult MeanField::solve_map(const FactorGraph& graph) const {
  Workspace workspace;
  return solve_map(graph, workspace);
}

MarginalResult MeanField::solve_marginals(const FactorGraph& graph) const {
  Workspace workspace;
  return solve_marginals(graph, workspace);
}

MapResult MeanField::solve_map(const FactorGraph& graph, Workspace& workspace) const {
  detail::MeanFieldBuffers& b = detail::buffers_of(workspace);
  MapResult r;
  best_fit(graph, options_, b, r);
  r.assignment.resize(b.q.size());
  for (std::size_t v = 0; v < b.q.size(); ++v) {
    Eigen::Index best = 0;
    b.q[v].maxCoeff(&best);
    r.assignment[v] = static_cast<int>(best);
  }
  r.energy = graph.energy(r.assignment);
  return r;
}

MarginalResult MeanField::solve_marginals(const FactorGraph& graph, Workspace& workspace) const {
  const Stopwatch watch;
  detail::MeanFieldBuffers& b = detail::buffers_of(workspace);
  MarginalResult r;
  best_fit(graph, options_, b, r);
  r.log_z = evidence_lower_bound(graph, b.q, &r.factor_beliefs, b);
  r.variable_beliefs = b.q;
  r.seconds = watch.seconds();
  return r;
}

MapResult MeanField::solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return solve_map(graph, detail::workspace_in<Workspace>(slot));
}

MarginalResult MeanField::solve_marginals_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return solve_marginals(graph, detail::workspace_in<Workspace>(slot));
}

}  // namespace pgm
