#pragma once
// Sequential tree-reweighted message passing, TRW-S (Kolmogorov 2006,
// "Convergent tree-reweighted message passing for energy minimization"),
// for pairwise models.
//
// The graph is covered by monotonic chains in variable-index order: a
// variable with b earlier and f later neighbours lies on max(b, f, 1) chains
// and shares its unary energy equally among them. One iteration is a forward
// pass (messages to later neighbours) and a backward pass (to earlier ones);
// the min-sum message of variable s to t is
//   M_st(x_t) = min_{x_s} [ theta_s(x_s) + sum_u M_us(x_s) ] / n_s - M_ts(x_s) + theta_st(x_s, x_t).
// After each iteration the solver computes the lower bound of the chain
// decomposition of the current reparameterisation (exact minimisation of
// every chain by dynamic programming) and a labelling by the sequential
// rule of the paper (Sec. 3.4). The bound is a proven lower bound on the
// minimal energy for any messages; the reported one is the best seen.
// On tree-structured models the bound meets the energy of the labelling,
// which is then optimal.
//
// Zero potentials are replaced by a finite cost above the spread of all
// finite energies (the bound stays valid; see graph_cut.hpp).

#include <string>

#include "pgm/inference.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/workspace.hpp"

namespace pgm {

namespace detail {
struct TrwSBuffers;
}  // namespace detail

/// A TrwS object is not changed by solving: one object may solve on several
/// threads at once. The buffers of a solve are its own, or those of the
/// Workspace it is given.
class TrwS : public MapSolver {
 public:
  /// The buffers of a solve (energy tables, messages, chain cover, labellings),
  /// kept from one solve to the next: once they have grown to a model's size,
  /// a solve given this workspace allocates only its result. A solve writes
  /// into the workspace: one workspace per thread. Results do not depend on
  /// what the workspace held before.
  using Workspace = SolverWorkspace<detail::TrwSBuffers>;

  struct Options {
    /// Maximum number of iterations (one forward and one backward pass each).
    int max_iterations = 100;
    /// Energy units. The run stops, converged, when the labelling's energy
    /// is within this of the lower bound, or when the lower bound rose by
    /// less than this in one iteration.
    double tolerance = 1e-6;
    /// Called after every iteration (change = rise of the lower bound,
    /// energy = best energy so far); returning false stops the run.
    IterationCallback callback;
    /// Wall-time limit of a solve in seconds (0 or infinity: none; >= 0): the
    /// run stops after the first iteration that ends past it, not converged,
    /// with StopReason::kTimeLimit.
    double max_seconds = 0.0;

    /// Throws OptionsError naming the bad field.
    void validate() const;
  };

  TrwS() : TrwS(Options{}) {}
  explicit TrwS(Options options);

  std::string name() const override { return "trw-s"; }
  /// The best labelling found and its energy; lower_bound is always set.
  /// Throws ModelError on factors of arity above two.
  MapResult solve(const FactorGraph& graph) const override;
  /// The same without conversion.
  MapResult solve(const PairwiseModel& model) const override;
  /// The same with the buffers of `workspace` (see Workspace); equal results.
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
