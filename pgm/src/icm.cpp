#include "pgm/icm.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include "detail/flattened_workspace.hpp"
#include "detail/workspace.hpp"
#include "local_moves.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

namespace {

constexpr EnumName<IcmOrder> kIcmOrderNames[] = {{IcmOrder::kIndex, "index"}, {IcmOrder::kRandom, "random"}};

constexpr EnumName<IcmStart> kIcmStartNames[] = {
    {IcmStart::kUnaryMaximum, "unary"}, {IcmStart::kGiven, "given"}, {IcmStart::kRandom, "random"}};

}  // namespace

std::string to_string(IcmOrder o) { return std::string(name_of(kIcmOrderNames, o)); }

IcmOrder parse_icm_order(std::string_view s) {
  return parse_name<OptionsError>(kIcmOrderNames, s, "order", kExpectedGotMessage);
}

std::string to_string(IcmStart s) { return std::string(name_of(kIcmStartNames, s)); }

IcmStart parse_icm_start(std::string_view s) {
  return parse_name<OptionsError>(kIcmStartNames, s, "start", kExpectedGotMessage);
}

void IcmOptions::validate() const {
  if (max_sweeps < 1) throw OptionsError("max_sweeps must be at least 1, got " + std::to_string(max_sweeps));
  if (restarts < 0) throw OptionsError("restarts must be at least 0, got " + std::to_string(restarts));
  if (start == IcmStart::kGiven && initial.empty()) {
    throw OptionsError("initial: start is 'given' but no initial assignment was set");
  }
  validate_max_seconds(max_seconds);
}

Icm::Icm(Options options) : options_(std::move(options)) { options_.validate(); }

// Everything a solve allocates besides its result, kept by Icm::Workspace.
struct detail::IcmBuffers {
  std::unique_ptr<std::mt19937_64> rng;
  std::vector<double> scores;
  std::vector<int> order, x;
  std::vector<char> dirty;
};

template class SolverWorkspace<detail::IcmBuffers>;

namespace {

// With `ws` the buffers are the workspace's, else the solve's own.
template <class Local>
MapResult run_icm(const Local& local, const IcmOptions& opt, detail::IcmBuffers* ws) {
  RunMonitor monitor(opt.callback, opt.max_seconds);
  const int n = local.num_variables();
  const auto un = static_cast<std::size_t>(n);
  // Seeding a Mersenne twister costs more than a sweep of a small graph, and
  // so does clearing the 2.5 kB of an empty std::optional holding one: only
  // when something is random.
  std::unique_ptr<std::mt19937_64> own_rng;
  std::unique_ptr<std::mt19937_64>& rng = ws ? ws->rng : own_rng;
  if (opt.order == IcmOrder::kRandom || opt.start == IcmStart::kRandom || opt.restarts > 0) {
    if (rng) {
      rng->seed(opt.seed);
    } else {
      rng = std::make_unique<std::mt19937_64>(opt.seed);
    }
  }
  // Without a workspace, the scores and dirty flags of small graphs live on
  // the stack: two heap allocations are a sizeable part of a solve on a scene
  // graph.
  constexpr int kSmall = 64;
  const int kmax = std::max(local.max_cardinality(), 1);
  double small_scores[kSmall];
  std::vector<double> own_scores;
  std::vector<double>& big_scores = ws ? ws->scores : own_scores;
  if (kmax > kSmall) big_scores.resize(static_cast<std::size_t>(kmax));
  double* scores = kmax > kSmall ? big_scores.data() : small_scores;
  // Only a random order needs a permutation (one allocation less per solve).
  const bool random_order = opt.order == IcmOrder::kRandom;
  std::vector<int> own_order;
  std::vector<int>& order = ws ? ws->order : own_order;
  order.resize(random_order ? un : 0);
  std::iota(order.begin(), order.end(), 0);

  MapResult best;
  best.energy = std::numeric_limits<double>::infinity();
  std::vector<int> own_x;
  std::vector<int>& x = ws ? ws->x : own_x;
  x.resize(un);
  char small_dirty[kSmall];
  std::vector<char> own_dirty;
  std::vector<char>& big_dirty = ws ? ws->dirty : own_dirty;
  if (n > kSmall) big_dirty.resize(un);
  char* dirty = n > kSmall ? big_dirty.data() : small_dirty;
  int total_sweeps = 0;
  bool stopped = false;  // by the callback or the time limit: no further runs
  bool have_best = false;
  StopReason best_reason = StopReason::kIterationLimit;  // how the best run ended
  double best_last_change = 0.0;

  for (int run = 0; run <= opt.restarts && !stopped; ++run) {
    if (run == 0 && opt.start == IcmStart::kGiven) {
      std::copy(opt.initial.begin(), opt.initial.end(), x.begin());
    } else if (run == 0 && opt.start == IcmStart::kUnaryMaximum) {
      detail::unary_maximum_start(local, x.data());
    } else {
      detail::random_start(local, *rng, x.data());
    }
    double energy = -local.log_score(x.data());
    bool converged = false;
    double last_change = 0.0;
    int sweeps = 0;
    // A variable whose neighbours kept their labels since it was last visited
    // would keep its own: skipping it gives the same run as a full sweep.
    std::fill_n(dirty, n, char{1});
    while (sweeps < opt.max_sweeps) {
      if (random_order) std::shuffle(order.begin(), order.end(), *rng);
      int changed = 0;
      double gain = 0.0;
      bool infinite_gain = false;
      for (int i = 0; i < n; ++i) {
        const int v = random_order ? order[static_cast<std::size_t>(i)] : i;
        if (!dirty[static_cast<std::size_t>(v)]) continue;
        dirty[static_cast<std::size_t>(v)] = 0;
        const int b = local.best_label(v, x.data(), scores);
        const double cur = scores[static_cast<std::size_t>(x[static_cast<std::size_t>(v)])];
        const double best = scores[static_cast<std::size_t>(b)];
        if (best > cur) {
          x[static_cast<std::size_t>(v)] = b;
          ++changed;
          if (cur == detail::kNegInf) {
            infinite_gain = true;
          } else {
            gain += best - cur;
          }
          local.for_each_neighbour(v, [&](VarIndex u) { dirty[static_cast<std::size_t>(u)] = 1; });
        }
      }
      ++sweeps;
      ++total_sweeps;
      const double e = !changed                                ? energy
                       : (infinite_gain || std::isinf(energy)) ? -local.log_score(x.data())
                                                               : energy - gain;
      last_change = detail::energy_decrease(energy, e);
      energy = e;
      if (changed == 0) converged = true;
      if (!monitor.iteration(IterationInfo{total_sweeps, last_change, energy}, converged)) break;
    }
    stopped = monitor.interrupted();
    energy = -local.log_score(x.data());  // drop the rounding of the running sum
    if (!have_best || energy < best.energy) {
      have_best = true;
      // The last run needs x no more (unless it is the workspace's).
      if (!ws && (run == opt.restarts || stopped)) {
        best.assignment = std::move(x);
      } else {
        best.assignment.assign(x.begin(), x.end());
      }
      best.energy = energy;
      best_reason = converged ? StopReason::kConverged : StopReason::kIterationLimit;
      best_last_change = last_change;
    }
  }
  monitor.finish(best, best_reason);
  best.last_change = best_last_change;  // of the run returned, not of the last sweep
  return best;
}

}  // namespace

MapResult Icm::solve(const PairwiseModel& model) const {
  detail::check_initial(options_.start, options_.initial, model.cardinalities());
  return run_icm(detail::PairwiseLocal(model), options_, nullptr);
}

MapResult Icm::solve(const PairwiseModel& model, Workspace& workspace) const {
  detail::check_initial(options_.start, options_.initial, model.cardinalities());
  return run_icm(detail::PairwiseLocal(model), options_, &detail::buffers_of(workspace));
}

MapResult Icm::solve(const FactorGraph& graph) const {
  detail::check_initial(options_.start, options_.initial, graph.cardinalities());
  if (graph.is_pairwise()) {
    const Stopwatch watch;
    const PairwiseModel m = PairwiseModel::from(graph);
    MapResult r = run_icm(detail::PairwiseLocal(m), options_, nullptr);
    r.energy = graph.energy(r.assignment);
    r.seconds = watch.seconds();
    return r;
  }
  MapResult r = run_icm(detail::GeneralLocal(graph), options_, nullptr);
  r.energy = graph.energy(r.assignment);
  return r;
}

MapResult Icm::solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  detail::check_initial(options_.start, options_.initial, graph.cardinalities());
  if (!graph.is_pairwise()) return solve(graph);
  return detail::solve_flattened<Workspace>(graph, slot, {}, [&](const PairwiseModel& m, Workspace& workspace) {
    MapResult r = run_icm(detail::PairwiseLocal(m), options_, &detail::buffers_of(workspace));
    r.energy = graph.energy(r.assignment);
    return r;
  });
}

}  // namespace pgm
