#include "pgm/task.hpp"

#include <stdexcept>

namespace pgm {

TaskResult solve_task(const FactorGraph& graph, UaiTask task, Method method, const MethodParams& params) {
  TaskResult result;
  result.task = task;
  if (task == UaiTask::kMap) {
    result.map = make_map_solver(method, params)->solve(graph);
    return result;
  }
  result.marginals = make_marginal_solver(method, params)->solve(graph);
  if (task == UaiTask::kPr && !result.marginals->log_z) {
    throw std::invalid_argument(to_string(method) + " gives no estimate of log Z (task PR)");
  }
  return result;
}

}  // namespace pgm
