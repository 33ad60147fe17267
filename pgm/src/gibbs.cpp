#include "pgm/gibbs.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "detail/workspace.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// Uniform in [0, 1) from 53 random bits (portable, unlike the standard
// distributions).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

// A run's state and estimates, kept by Gibbs::Workspace.
struct detail::GibbsBuffers {
  RunStats stats;
  Assignment x;
  Assignment best;
  double best_energy = std::numeric_limits<double>::infinity();
  std::vector<Eigen::ArrayXd> variable_beliefs;
  std::vector<Eigen::ArrayXd> factor_beliefs;
  std::vector<double> logit, prob;
};

template class SolverWorkspace<detail::GibbsBuffers>;

void Gibbs::Options::validate() const {
  if (burn_in < 0) throw OptionsError("gibbs: burn_in must be >= 0, got " + std::to_string(burn_in));
  if (num_samples < 1) {
    throw OptionsError("gibbs: num_samples must be at least 1, got " + std::to_string(num_samples));
  }
  if (thinning < 1) throw OptionsError("gibbs: thinning must be at least 1, got " + std::to_string(thinning));
  validate_max_seconds(max_seconds, "gibbs: ");
}

Gibbs::Gibbs(Options options) : options_(std::move(options)) { options_.validate(); }

void Gibbs::sample(const FactorGraph& graph, detail::GibbsBuffers& run) const {
  RunMonitor monitor(options_.callback, options_.max_seconds);
  const int n = graph.num_variables();
  std::mt19937_64 rng(options_.seed);
  run.stats = RunStats{};

  Assignment& x = run.x;
  x.resize(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) {
    x[static_cast<std::size_t>(v)] = static_cast<int>(uniform01(rng) * graph.cardinality(v));
  }
  run.variable_beliefs.resize(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v)
    run.variable_beliefs[static_cast<std::size_t>(v)] = Eigen::ArrayXd::Zero(graph.cardinality(v));
  run.factor_beliefs.resize(static_cast<std::size_t>(graph.num_factors()));
  for (int f = 0; f < graph.num_factors(); ++f) {
    run.factor_beliefs[static_cast<std::size_t>(f)] =
        Eigen::ArrayXd::Zero(static_cast<Eigen::Index>(graph.factor(f).size()));
  }
  run.best = x;
  run.best_energy = graph.energy(x);

  const auto k_max = static_cast<std::size_t>(std::max(1, graph.max_cardinality()));
  std::vector<double>& logit = run.logit;
  std::vector<double>& prob = run.prob;
  logit.resize(k_max);
  prob.resize(k_max);
  const int total_sweeps = options_.burn_in + options_.num_samples * options_.thinning;
  int collected = 0;

  for (int sweep = 1; sweep <= total_sweeps; ++sweep) {
    const bool keep = sweep > options_.burn_in && (sweep - options_.burn_in) % options_.thinning == 0;
    for (int v = 0; v < n; ++v) {
      const auto vi = static_cast<std::size_t>(v);
      const int k = graph.cardinality(v);
      std::fill(logit.begin(), logit.begin() + k, 0.0);
      for (const FactorSlot& slot : graph.factors_of(v)) {
        const Factor& f = graph.factor(slot.factor);
        const std::size_t stride = f.stride(slot.position);
        const std::size_t base = f.index_of(x) - stride * static_cast<std::size_t>(x[vi]);
        const auto& t = f.log_table();
        for (int a = 0; a < k; ++a) {
          logit[static_cast<std::size_t>(a)] +=
              t[static_cast<Eigen::Index>(base + stride * static_cast<std::size_t>(a))];
        }
      }
      double top = kNegInf;
      for (int a = 0; a < k; ++a) top = std::max(top, logit[static_cast<std::size_t>(a)]);
      double sum = 0.0;
      for (int a = 0; a < k; ++a) {
        const double p = top == kNegInf ? 1.0 : std::exp(logit[static_cast<std::size_t>(a)] - top);
        prob[static_cast<std::size_t>(a)] = p;
        sum += p;
      }
      double r = uniform01(rng) * sum;
      int label = k - 1;
      for (int a = 0; a < k; ++a) {
        r -= prob[static_cast<std::size_t>(a)];
        if (r < 0.0) {
          label = a;
          break;
        }
      }
      // Never land on a zero-probability label through rounding.
      while (prob[static_cast<std::size_t>(label)] == 0.0) --label;
      x[vi] = label;
      if (keep && options_.rao_blackwell) {
        auto& b = run.variable_beliefs[vi];
        for (int a = 0; a < k; ++a) b[a] += prob[static_cast<std::size_t>(a)] / sum;
      }
    }
    if (keep) {
      ++collected;
      if (!options_.rao_blackwell) {
        for (int v = 0; v < n; ++v)
          run.variable_beliefs[static_cast<std::size_t>(v)][x[static_cast<std::size_t>(v)]] += 1.0;
      }
      for (int f = 0; f < graph.num_factors(); ++f) {
        run.factor_beliefs[static_cast<std::size_t>(f)][static_cast<Eigen::Index>(graph.factor(f).index_of(x))] += 1.0;
      }
    }
    const double e = graph.energy(x);
    if (e < run.best_energy) {
      run.best_energy = e;
      run.best = x;
    }
    if (!monitor.iteration({sweep, std::numeric_limits<double>::quiet_NaN(), e}, sweep == total_sweeps)) break;
  }
  // A run stopped before its first sample falls back to uniform beliefs.
  // In place (a temporary array would be an allocation per variable).
  for (auto& b : run.variable_beliefs) {
    const double s = b.sum();
    if (s > 0.0) {
      b /= s;
    } else {
      b.setConstant(1.0 / static_cast<double>(b.size()));
    }
  }
  for (auto& b : run.factor_beliefs) {
    if (collected > 0) {
      b /= static_cast<double>(collected);
    } else {
      b.setConstant(1.0 / static_cast<double>(b.size()));
    }
  }
  monitor.finish(run.stats, StopReason::kCompleted);
}

MapResult Gibbs::solve_map(const FactorGraph& graph) const {
  Workspace workspace;
  return solve_map(graph, workspace);
}

MarginalResult Gibbs::solve_marginals(const FactorGraph& graph) const {
  Workspace workspace;
  return solve_marginals(graph, workspace);
}

MapResult Gibbs::solve_map(const FactorGraph& graph, Workspace& workspace) const {
  detail::GibbsBuffers& run = detail::buffers_of(workspace);
  sample(graph, run);
  MapResult r;
  static_cast<RunStats&>(r) = run.stats;
  r.assignment = run.best;
  r.energy = run.best_energy;
  return r;
}

MarginalResult Gibbs::solve_marginals(const FactorGraph& graph, Workspace& workspace) const {
  detail::GibbsBuffers& run = detail::buffers_of(workspace);
  sample(graph, run);
  MarginalResult r;
  static_cast<RunStats&>(r) = run.stats;
  r.variable_beliefs = run.variable_beliefs;
  r.factor_beliefs = run.factor_beliefs;
  return r;
}

MapResult Gibbs::solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return solve_map(graph, detail::workspace_in<Workspace>(slot));
}

MarginalResult Gibbs::solve_marginals_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return solve_marginals(graph, detail::workspace_in<Workspace>(slot));
}

}  // namespace pgm
