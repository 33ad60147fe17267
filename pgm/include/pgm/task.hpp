#pragma once
// One inference task (MAR, PR or MAP) on a model by method name: the run
// behind `pgm infer` and the Python module's `pgm.infer`.

#include <optional>

#include "pgm/factor_graph.hpp"
#include "pgm/inference.hpp"
#include "pgm/methods.hpp"
#include "pgm/uai_format.hpp"

namespace pgm {

/// What solve_task returns: `map` is set for kMap, `marginals` for kMar and
/// kPr (whose log_z is then set).
struct TaskResult {
  UaiTask task = UaiTask::kMar;
  std::optional<MapResult> map;
  std::optional<MarginalResult> marginals;
};

/// Runs `method` with `params` (methods.hpp) on `graph` for `task`. Throws
/// OptionsError when the method does not support the task or a parameter is
/// unknown or invalid, and std::invalid_argument for task kPr with a method
/// that gives no estimate of log Z. Clamp evidence first with
/// FactorGraph::clamped.
TaskResult solve_task(const FactorGraph& graph, UaiTask task, Method method, const MethodParams& params = {});

}  // namespace pgm
