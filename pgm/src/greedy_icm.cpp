#include "pgm/greedy_icm.hpp"

#include <cmath>
#include <random>
#include <vector>

#include "detail/flattened_workspace.hpp"
#include "detail/workspace.hpp"
#include "local_moves.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

void GreedyIcmOptions::validate() const {
  if (max_steps < 1) throw OptionsError("max_steps must be at least 1, got " + std::to_string(max_steps));
  if (start == IcmStart::kGiven && initial.empty()) {
    throw OptionsError("initial: start is 'given' but no initial assignment was set");
  }
  validate_max_seconds(max_seconds);
}

GreedyIcm::GreedyIcm(Options options) : options_(std::move(options)) { options_.validate(); }

// Everything a solve allocates besides its result, kept by GreedyIcm::Workspace.
struct detail::GreedyIcmBuffers {
  std::vector<int> x, target;
  std::vector<double> scores, gain;
};

template class SolverWorkspace<detail::GreedyIcmBuffers>;

namespace {

template <class Local>
MapResult run_greedy(const Local& local, const GreedyIcmOptions& opt, detail::GreedyIcmBuffers& b) {
  RunMonitor monitor(opt.callback, opt.max_seconds);
  const int n = local.num_variables();
  const auto un = static_cast<std::size_t>(n);
  std::vector<int>& x = b.x;
  x.resize(un);
  if (opt.start == IcmStart::kGiven) {
    std::copy(opt.initial.begin(), opt.initial.end(), x.begin());
  } else if (opt.start == IcmStart::kUnaryMaximum) {
    detail::unary_maximum_start(local, x.data());
  } else {
    std::mt19937_64 rng(opt.seed);
    detail::random_start(local, rng, x.data());
  }

  std::vector<double>& scores = b.scores;
  scores.resize(static_cast<std::size_t>(std::max(local.max_cardinality(), 1)));
  std::vector<double>& gain = b.gain;  // best energy decrease of one flip of v (0: none)
  gain.assign(un, 0.0);
  std::vector<int>& target = b.target;
  target.assign(un, 0);
  auto refresh = [&](VarIndex v) {
    const int b = local.best_label(v, x.data(), scores.data());
    const double cur = scores[static_cast<std::size_t>(x[static_cast<std::size_t>(v)])];
    const double best = scores[static_cast<std::size_t>(b)];
    gain[static_cast<std::size_t>(v)] = best > cur ? best - cur : 0.0;
    target[static_cast<std::size_t>(v)] = b;
  };
  for (int v = 0; v < n; ++v) refresh(v);

  MapResult r;
  double energy = -local.log_score(x.data());
  int steps = 0;
  bool converged = false;
  while (true) {
    int pick = -1;
    for (int v = 0; v < n; ++v) {
      if (gain[static_cast<std::size_t>(v)] > 0.0 &&
          (pick < 0 || gain[static_cast<std::size_t>(v)] > gain[static_cast<std::size_t>(pick)])) {
        pick = v;
      }
    }
    if (pick < 0) {
      converged = true;
      break;
    }
    if (steps >= opt.max_steps) break;
    const double g = gain[static_cast<std::size_t>(pick)];
    x[static_cast<std::size_t>(pick)] = target[static_cast<std::size_t>(pick)];
    ++steps;
    refresh(pick);
    local.for_each_neighbour(pick, refresh);
    // An infinite gain leaves an impossible assignment: recompute rather than inf - inf.
    const double e = std::isinf(g) || std::isinf(energy) ? -local.log_score(x.data()) : energy - g;
    const double change = detail::energy_decrease(energy, e);
    energy = e;
    if (!monitor.iteration(IterationInfo{steps, change, energy})) break;
  }
  r.assignment.assign(x.begin(), x.end());
  r.energy = -local.log_score(x.data());
  monitor.finish(r, converged ? StopReason::kConverged : StopReason::kIterationLimit);
  return r;
}

}  // namespace

MapResult GreedyIcm::solve(const PairwiseModel& model) const {
  detail::check_initial(options_.start, options_.initial, model.cardinalities());
  detail::GreedyIcmBuffers buffers;
  return run_greedy(detail::PairwiseLocal(model), options_, buffers);
}

MapResult GreedyIcm::solve(const PairwiseModel& model, Workspace& workspace) const {
  detail::check_initial(options_.start, options_.initial, model.cardinalities());
  return run_greedy(detail::PairwiseLocal(model), options_, detail::buffers_of(workspace));
}

MapResult GreedyIcm::solve(const FactorGraph& graph) const {
  detail::check_initial(options_.start, options_.initial, graph.cardinalities());
  const Stopwatch watch;
  MapResult r;
  detail::GreedyIcmBuffers buffers;
  if (graph.is_pairwise()) {
    const PairwiseModel m = PairwiseModel::from(graph);
    r = run_greedy(detail::PairwiseLocal(m), options_, buffers);
  } else {
    r = run_greedy(detail::GeneralLocal(graph), options_, buffers);
  }
  r.energy = graph.energy(r.assignment);
  r.seconds = watch.seconds();
  return r;
}

MapResult GreedyIcm::solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  detail::check_initial(options_.start, options_.initial, graph.cardinalities());
  if (!graph.is_pairwise()) return solve(graph);
  return detail::solve_flattened<Workspace>(graph, slot, {}, [&](const PairwiseModel& m, Workspace& workspace) {
    MapResult r = run_greedy(detail::PairwiseLocal(m), options_, detail::buffers_of(workspace));
    r.energy = graph.energy(r.assignment);
    return r;
  });
}

}  // namespace pgm
