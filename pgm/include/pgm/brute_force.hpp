#pragma once
// Exact inference by enumerating every joint assignment: the reference every
// other algorithm of the library is tested against. Cost O(S * F * a) for S
// joint states, F factors of arity at most a; S is limited by
// Options::max_states.

#include <cstdint>
#include <string>

#include "pgm/map_marginal_solver.hpp"
#include "pgm/workspace.hpp"

namespace pgm {

struct BruteForceOptions {
  /// Largest number of joint assignments (product of all cardinalities) the
  /// solver accepts; larger models throw InferenceError before any work.
  std::uint64_t max_states = std::uint64_t{1} << 24;
  /// Whether solve_marginals also fills MarginalResult::factor_beliefs.
  bool factor_beliefs = true;

  /// Throws OptionsError naming the bad field (max_states must be >= 1).
  void validate() const;
};

namespace detail {
struct BruteForceBuffers;
}  // namespace detail

class BruteForce : public MapMarginalSolver {
 public:
  using Options = BruteForceOptions;

  /// The buffers of a solve (the enumeration's labels and the table index of
  /// every factor), kept from one solve to the next, MAP and marginals: once
  /// they have grown to a model's numbers of variables and factors, a solve
  /// given this workspace allocates only its result (the assignment; the
  /// beliefs and their vectors). One workspace per thread; results are
  /// exactly those of a solve without one.
  using Workspace = SolverWorkspace<detail::BruteForceBuffers>;

  explicit BruteForce(Options options = {});

  std::string name() const override { return "brute_force"; }

  /// A minimal-energy assignment; among ties the lexicographically smallest
  /// (variable 0 most significant). energy = lower_bound = its energy
  /// (+infinity when every assignment violates a hard constraint; the
  /// assignment is then all zeros). iterations = 1, converged = true.
  using MapMarginalSolver::solve_map;  // the PairwiseModel overload, through to_factor_graph()
  MapResult solve_map(const FactorGraph& graph) const override;
  /// The same with the buffers of `workspace` (see Workspace); equal results.
  MapResult solve_map(const FactorGraph& graph, Workspace& workspace) const;
  /// solve_map(graph, workspace) with a Workspace held in `slot`.
  MapResult solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;

  /// Exact variable and factor beliefs and log Z (log-sum-exp over all
  /// assignments). When Z = 0 (no assignment is possible) log_z = -infinity
  /// and every belief is uniform. iterations = 1, converged = true.
  MarginalResult solve_marginals(const FactorGraph& graph) const override;
  /// The same with the buffers of `workspace` (see Workspace); equal results.
  MarginalResult solve_marginals(const FactorGraph& graph, Workspace& workspace) const;
  /// solve_marginals(graph, workspace) with a Workspace held in `slot`.
  MarginalResult solve_marginals_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace pgm
