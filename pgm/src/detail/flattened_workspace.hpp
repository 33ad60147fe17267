#pragma once
// What a solver with a pairwise path keeps in a WorkspaceSlot
// (pgm/inference.hpp): the PairwiseModel it flattens each FactorGraph into,
// refilled in place (PairwiseModel::assign), and its own Workspace. Once both
// have grown to a graph's size, a solve through the slot of a graph of at most
// that size allocates only its result.

#include <string_view>
#include <utility>

#include "pgm/factor_graph.hpp"
#include "pgm/inference.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm::detail {

template <class Workspace>
struct FlattenedWorkspace {
  PairwiseModel model;
  Workspace workspace;
};

/// The FlattenedWorkspace of `Workspace` in `slot` (a new one when the slot is
/// empty or holds another solver's).
template <class Workspace>
FlattenedWorkspace<Workspace>& flattened_workspace_in(WorkspaceSlot& slot) {
  return workspace_in<FlattenedWorkspace<Workspace>>(slot);
}

/// What a solve(graph) that flattens `graph` for `method` (PairwiseModel::from)
/// and solves the model with a workspace of its own returns: `solve(model,
/// workspace)` on the slot's model, refilled from `graph`, and the slot's
/// workspace; seconds include the flattening.
template <class Workspace, class Solve>
auto solve_flattened(const FactorGraph& graph, WorkspaceSlot& slot, std::string_view method, Solve&& solve) {
  const Stopwatch watch;
  FlattenedWorkspace<Workspace>& held = flattened_workspace_in<Workspace>(slot);
  held.model.assign(graph, method);
  auto result = std::forward<Solve>(solve)(std::as_const(held.model), held.workspace);
  result.seconds = watch.seconds();
  return result;
}

}  // namespace pgm::detail
