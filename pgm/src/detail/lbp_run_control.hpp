#pragma once
// The iteration loop that loopy BP's engines (lbp_pairwise_engine.hpp,
// lbp_general_engine.hpp) share: the schedule, the stopping rule and the
// iteration callback.

#include <limits>

#include "pgm/inference.hpp"
#include "pgm/loopy_bp.hpp"

namespace pgm::detail {

struct RunControl {
  BpSchedule schedule;
  double tolerance;
  int max_iterations;
  const IterationCallback* callback;
};

inline RunControl control(const LoopyBpOptions& o) {
  return RunControl{o.schedule, o.tolerance, o.max_iterations, &o.callback};
}

// Runs iterations of an engine (sweep_parallel, sweep_sequential,
// residual_iteration) and fills the stats.
template <class Engine>
void iterate(Engine& en, const RunControl& rc, RunStats& stats) {
  if (rc.schedule == BpSchedule::kResidual) en.residual_init();
  for (int it = 1; it <= rc.max_iterations; ++it) {
    double change = 0.0;
    switch (rc.schedule) {
      case BpSchedule::kParallel: change = en.sweep_parallel(); break;
      case BpSchedule::kSequential: change = en.sweep_sequential(); break;
      case BpSchedule::kResidual: change = en.residual_iteration(rc.tolerance); break;
    }
    stats.iterations = it;
    stats.last_change = change;
    const bool done = change < rc.tolerance;
    if (done) stats.converged = true;
    if (*rc.callback && !(*rc.callback)(IterationInfo{it, change, std::numeric_limits<double>::quiet_NaN()})) {
      stats.converged = false;
      return;
    }
    if (done) return;
  }
}

}  // namespace pgm::detail
