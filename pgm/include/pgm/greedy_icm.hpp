#pragma once
// Greedy ICM: at every step apply the single-variable label change with the
// largest energy decrease (ties: lowest variable, then lowest label), until no
// change decreases the energy. Ends in a local optimum with respect to single
// flips (when not cut short by max_steps or the callback) and never worse than
// its start.

#include <cstdint>
#include <string>

#include "pgm/icm.hpp"
#include "pgm/inference.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/workspace.hpp"

namespace pgm {

struct GreedyIcmOptions {
  IcmStart start = IcmStart::kUnaryMaximum;
  /// The start when start == kGiven: one label per variable.
  Assignment initial;
  /// Upper limit on flips (>= 1).
  int max_steps = 1000000;
  /// Seeds the random start.
  std::uint64_t seed = 1;
  /// Called after every flip with the step number, the energy decrease of the
  /// flip and the energy after it; false stops (converged = false).
  IterationCallback callback;
  /// Wall-time limit of a solve in seconds (0 or infinity: none; >= 0): the
  /// run stops after the first flip that ends past it, not converged,
  /// with StopReason::kTimeLimit.
  double max_seconds = 0.0;

  /// Throws OptionsError naming the bad field.
  void validate() const;
};

namespace detail {
struct GreedyIcmBuffers;
}  // namespace detail

/// A GreedyIcm object is not changed by solving: one object may solve on
/// several threads at once.
class GreedyIcm : public MapSolver {
 public:
  using Options = GreedyIcmOptions;

  /// The buffers of a pairwise solve (labels, gains, targets, scores), kept
  /// from one solve to the next: once they have grown to a model's size, a
  /// solve given this workspace allocates only its result (see
  /// pgm/workspace.hpp). One workspace per thread.
  using Workspace = SolverWorkspace<detail::GreedyIcmBuffers>;

  explicit GreedyIcm(Options options = {});

  std::string name() const override { return "greedy-icm"; }
  MapResult solve(const FactorGraph& graph) const override;
  /// The pairwise path without conversion.
  MapResult solve(const PairwiseModel& model) const override;
  /// The same with the buffers of `workspace`; equal results.
  MapResult solve(const PairwiseModel& model, Workspace& workspace) const;
  /// solve(graph) keeping the flattened model and a Workspace in `slot` (see
  /// AnyWorkspace): exactly what solve(graph) returns; a repeated solve of
  /// graphs of the same size allocates only its result.
  MapResult solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace pgm
