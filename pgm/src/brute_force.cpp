#include "pgm/brute_force.hpp"

#include <cmath>
#include <limits>

#include "detail/workspace.hpp"
#include "pgm/inference_error.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

// Everything a solve allocates besides its result, kept by
// BruteForce::Workspace: the enumeration's labels and factor indices.
struct detail::BruteForceBuffers {
  Assignment labels;
  std::vector<std::size_t> index;
};

template class SolverWorkspace<detail::BruteForceBuffers>;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t checked_states(const FactorGraph& graph, std::uint64_t limit) {
  std::uint64_t states = 1;
  for (int k : graph.cardinalities()) {
    const auto kk = static_cast<std::uint64_t>(k);
    if (states > limit / kk) {
      throw InferenceError("brute force: the model has more than " + std::to_string(limit) +
                           " joint states (Options::max_states); use the junction tree");
    }
    states *= kk;
  }
  return states;
}

// Walks all assignments in lexicographic order (last variable fastest) and
// keeps every factor's table index up to date, so a step costs the factors of
// the variables that changed rather than a full re-indexing. The labels and
// indices are those of `b`, set to the first assignment.
class Enumerator {
 public:
  Enumerator(const FactorGraph& g, detail::BruteForceBuffers& b) : g_(g), labels_(b.labels), index_(b.index) {
    labels_.assign(static_cast<std::size_t>(g.num_variables()), 0);
    index_.assign(static_cast<std::size_t>(g.num_factors()), 0);
  }

  const Assignment& labels() const { return labels_; }
  std::size_t index(FactorIndex f) const { return index_[static_cast<std::size_t>(f)]; }

  double log_score() const {
    double s = 0.0;
    for (FactorIndex f = 0; f < g_.num_factors(); ++f) {
      s += g_.factor(f).log_table()[static_cast<Eigen::Index>(index_[static_cast<std::size_t>(f)])];
    }
    return s;
  }

  /// Advances to the next assignment; false after the last one.
  bool next() {
    for (VarIndex v = g_.num_variables(); v-- > 0;) {
      const auto vi = static_cast<std::size_t>(v);
      const int k = g_.cardinality(v);
      if (labels_[vi] + 1 < k) {
        ++labels_[vi];
        for (const FactorSlot& s : g_.factors_of(v)) {
          index_[static_cast<std::size_t>(s.factor)] += g_.factor(s.factor).stride(s.position);
        }
        return true;
      }
      for (const FactorSlot& s : g_.factors_of(v)) {
        index_[static_cast<std::size_t>(s.factor)] -=
            g_.factor(s.factor).stride(s.position) * static_cast<std::size_t>(k - 1);
      }
      labels_[vi] = 0;
    }
    return false;
  }

 private:
  const FactorGraph& g_;
  Assignment& labels_;
  std::vector<std::size_t>& index_;
};

MapResult solve_map_in(const BruteForceOptions& options, const FactorGraph& graph, detail::BruteForceBuffers& b) {
  const Stopwatch watch;
  checked_states(graph, options.max_states);
  Enumerator e(graph, b);
  MapResult r;
  r.assignment.assign(static_cast<std::size_t>(graph.num_variables()), 0);
  double best = -kInf;
  do {
    const double s = e.log_score();
    if (s > best) {  // strict: the first (lexicographically smallest) optimum wins
      best = s;
      r.assignment = e.labels();
    }
  } while (e.next());
  r.energy = -best;
  r.lower_bound = r.energy;
  finish_single_pass(r, watch, StopReason::kExact);
  return r;
}

MarginalResult solve_marginals_in(const BruteForceOptions& options, const FactorGraph& graph,
                                  detail::BruteForceBuffers& b) {
  const Stopwatch watch;
  checked_states(graph, options.max_states);
  double max_score = -kInf;
  {
    Enumerator e(graph, b);
    do {
      max_score = std::max(max_score, e.log_score());
    } while (e.next());
  }
  MarginalResult r;
  r.variable_beliefs.reserve(static_cast<std::size_t>(graph.num_variables()));
  for (VarIndex v = 0; v < graph.num_variables(); ++v) {
    r.variable_beliefs.push_back(Eigen::ArrayXd::Zero(graph.cardinality(v)));
  }
  if (options.factor_beliefs) {
    r.factor_beliefs.reserve(static_cast<std::size_t>(graph.num_factors()));
    for (const Factor& f : graph.factors()) {
      r.factor_beliefs.push_back(Eigen::ArrayXd::Zero(static_cast<Eigen::Index>(f.size())));
    }
  }
  double z = 0.0;  // relative to exp(max_score)
  if (max_score > -kInf) {
    Enumerator e(graph, b);
    do {
      const double s = e.log_score();
      if (s == -kInf) continue;
      const double w = std::exp(s - max_score);
      z += w;
      const Assignment& a = e.labels();
      for (std::size_t v = 0; v < a.size(); ++v) r.variable_beliefs[v][a[v]] += w;
      if (options.factor_beliefs) {
        for (FactorIndex f = 0; f < graph.num_factors(); ++f) {
          r.factor_beliefs[static_cast<std::size_t>(f)][static_cast<Eigen::Index>(e.index(f))] += w;
        }
      }
    } while (e.next());
  }
  auto normalise = [z](Eigen::ArrayXd& b) {
    if (z > 0.0) {
      b /= z;
    } else {
      b.setConstant(1.0 / static_cast<double>(b.size()));
    }
  };
  for (auto& b : r.variable_beliefs) normalise(b);
  for (auto& b : r.factor_beliefs) normalise(b);
  r.log_z = z > 0.0 ? max_score + std::log(z) : -kInf;
  finish_single_pass(r, watch, StopReason::kExact);
  return r;
}

}  // namespace

void BruteForceOptions::validate() const {
  if (max_states < 1) throw OptionsError("brute force: max_states must be at least 1");
}

BruteForce::BruteForce(Options options) : options_(options) { options_.validate(); }

MapResult BruteForce::solve_map(const FactorGraph& graph) const {
  detail::BruteForceBuffers b;
  return solve_map_in(options_, graph, b);
}

MapResult BruteForce::solve_map(const FactorGraph& graph, Workspace& workspace) const {
  return solve_map_in(options_, graph, detail::buffers_of(workspace));
}

MapResult BruteForce::solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return solve_map(graph, detail::workspace_in<Workspace>(slot));
}

MarginalResult BruteForce::solve_marginals(const FactorGraph& graph) const {
  detail::BruteForceBuffers b;
  return solve_marginals_in(options_, graph, b);
}

MarginalResult BruteForce::solve_marginals(const FactorGraph& graph, Workspace& workspace) const {
  return solve_marginals_in(options_, graph, detail::buffers_of(workspace));
}

MarginalResult BruteForce::solve_marginals_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return solve_marginals(graph, detail::workspace_in<Workspace>(slot));
}

}  // namespace pgm
