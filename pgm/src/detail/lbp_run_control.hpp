#pragma once
// The iteration loop that loopy BP's engines (lbp_pairwise_engine.hpp,
// lbp_general_engine.hpp) share: the schedule, the stopping rule and the
// iteration callback and time limit (pgm/run_monitor.hpp).

#include <limits>

#include "pgm/inference.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm::detail {

struct RunControl {
  BpSchedule schedule;
  double tolerance;
  int max_iterations;
  const IterationCallback* callback;
  double max_seconds;
};

inline RunControl control(const LoopyBpOptions& o) {
  return RunControl{o.schedule, o.tolerance, o.max_iterations, &o.callback, o.max_seconds};
}

// Runs iterations of an engine (sweep_parallel, sweep_sequential,
// residual_iteration) under a RunMonitor and fills the stats.
template <class Engine>
void iterate(Engine& en, const RunControl& rc, RunStats& stats) {
  RunMonitor monitor(*rc.callback, rc.max_seconds);
  if (rc.schedule == BpSchedule::kResidual) en.residual_init();
  bool done = false;
  for (int it = 1; it <= rc.max_iterations; ++it) {
    double change = 0.0;
    switch (rc.schedule) {
      case BpSchedule::kParallel: change = en.sweep_parallel(); break;
      case BpSchedule::kSequential: change = en.sweep_sequential(); break;
      case BpSchedule::kResidual: change = en.residual_iteration(rc.tolerance); break;
    }
    done = change < rc.tolerance;
    if (!monitor.iteration(IterationInfo{it, change, std::numeric_limits<double>::quiet_NaN()}, done)) break;
  }
  monitor.finish(stats, done ? StopReason::kConverged : StopReason::kIterationLimit);
}

}  // namespace pgm::detail
