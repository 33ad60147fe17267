#pragma once
// Exact MAP for binary pairwise models with submodular terms by one s-t
// minimum cut (Kolmogorov & Zabih 2004), with the max-flow algorithm of
// Boykov & Kolmogorov 2004 (run step for step as Boost.Graph's
// boykov_kolmogorov_max_flow runs it, on a graph the solver keeps). Also the
// shared vocabulary of the move-making algorithms built on cuts
// (AlphaExpansion, AlphaBetaSwap).
//
// Submodularity. A pairwise energy term E(x_i, x_j) of two binary variables
// is submodular when E(0,0) + E(1,1) <= E(0,1) + E(1,0) (energy = minus
// log-potential), compared with a relative tolerance of 1e-12 of the four
// magnitudes so that rounding never makes a true metric or submodular term
// fail. A term that violates it cannot be represented by a cut.
//  - NonSubmodular::kReject (GraphCut's default): such a term throws
//    ModelError naming the edge. An exact method refuses what it cannot solve
//    exactly.
//  - NonSubmodular::kTruncate (opt-in for GraphCut, the default of the move
//    makers, which are approximate anyway): the term is replaced by a
//    submodular upper bound (Rother et al. 2005, "truncation"): the
//    off-diagonal entries are raised by the excess, split equally (the move
//    makers raise only entries the current labelling does not use). The
//    result then reports how many terms were truncated
//    (MapResult::truncated_terms) and by how much, and claims nothing more:
//    no lower bound, GraphCut says converged = false, and the move makers'
//    approximation guarantees do not hold.
//
// Zero potentials (log-potential -infinity) become a finite cost larger than
// the spread of all finite energies of the model, so the cut never overflows
// and still minimises the number of violated hard constraints first.

#include <string>
#include <string_view>
#include <utility>

#include "pgm/inference.hpp"
#include "pgm/workspace.hpp"

namespace pgm {

/// Treatment of pairwise terms that violate submodularity (see above).
enum class NonSubmodular {
  kTruncate,  // raise off-diagonal entries to the nearest submodular term, report it
  kReject,    // throw ModelError naming the edge
};

std::string to_string(NonSubmodular t);  // "truncate" | "reject"
/// Parses a name printed by to_string; throws OptionsError listing the names.
NonSubmodular parse_non_submodular(std::string_view name);

namespace detail {
struct GraphCutBuffers;
struct MoveMakingBuffers;
}  // namespace detail

/// Options of the move-making solvers (AlphaExpansion, AlphaBetaSwap).
struct MoveMakingOptions {
  /// Maximum number of sweeps; one sweep tries every move of the method once,
  /// in order (alpha-expansion: every label; alpha-beta swap: every pair of
  /// labels, lexicographically).
  int max_sweeps = 100;
  /// Treatment of moves whose pairwise terms are not submodular (truncation
  /// is reported in MapResult::truncated_terms).
  NonSubmodular non_submodular = NonSubmodular::kTruncate;
  /// Called after every sweep (change = energy decrease of the sweep);
  /// returning false stops the run.
  IterationCallback callback;
  /// Wall-time limit of a solve in seconds (0 or infinity: none; >= 0): the
  /// run stops after the first iteration that ends past it, not converged,
  /// with StopReason::kTimeLimit.
  double max_seconds = 0.0;

  /// Throws OptionsError naming the bad field.
  void validate() const;
};

/// MapResult of the cut-based solvers.
/// MapResult::truncated_terms counts the truncated terms (0: every cut was
/// exact).
struct GraphCutResult : MapResult {
  /// Largest amount (energy units) by which one entry was raised.
  double max_truncation = 0.0;
  /// Number of s-t minimum cuts solved.
  int cuts = 0;
};

/// Base of the move-making solvers (AlphaExpansion, AlphaBetaSwap): both
/// start from the labelling that minimises each unary energy and run sweeps of
/// moves. Result: iterations = sweeps, converged = a sweep changed nothing.
/// Throws ModelError on factors of arity above two, or on a non-submodular
/// move under NonSubmodular::kReject.
/// A solver object is not changed by solving: one object may solve on several
/// threads at once.
class MoveMakingSolver : public MapSolver {
 public:
  using Options = MoveMakingOptions;

  /// The buffers of a pairwise solve (energy tables, the labellings, the cut
  /// and its max-flow graph), kept from one solve to the next and shared by
  /// both move makers: once they have grown to a model's size, a solve given
  /// this workspace allocates only its result (see pgm/workspace.hpp). One
  /// workspace per thread.
  using Workspace = SolverWorkspace<detail::MoveMakingBuffers>;

  MapResult solve(const FactorGraph& graph) const override { return run(graph); }
  /// The same without conversion.
  MapResult solve(const PairwiseModel& model) const override { return run(model); }
  /// The same with the buffers of `workspace`; equal results.
  MapResult solve(const PairwiseModel& model, Workspace& workspace) const { return run(model, workspace); }
  /// As solve(), with the truncation report.
  virtual GraphCutResult run(const FactorGraph& graph) const = 0;
  virtual GraphCutResult run(const PairwiseModel& model) const = 0;
  virtual GraphCutResult run(const PairwiseModel& model, Workspace& workspace) const = 0;
  /// solve(graph) keeping the flattened model and a Workspace in `slot` (see
  /// AnyWorkspace): exactly what solve(graph) returns; a repeated solve of
  /// graphs of the same size allocates only its result.
  MapResult solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;

  const Options& options() const { return options_; }

 protected:
  explicit MoveMakingSolver(Options options) : options_(std::move(options)) { options_.validate(); }

 private:
  Options options_;
};

/// A GraphCut object is not changed by solving: one object may solve on
/// several threads at once.
class GraphCut : public MapSolver {
 public:
  /// The buffers of a solve (energy tables, the cut and its max-flow graph),
  /// kept from one solve to the next: once they have grown to a model's size,
  /// a solve given this workspace allocates only its result (see
  /// pgm/workspace.hpp). One workspace per thread.
  using Workspace = SolverWorkspace<detail::GraphCutBuffers>;

  struct Options {
    /// Treatment of non-submodular pairwise terms: refused by default, since
    /// a truncated cut is no longer exact (see the top of this file).
    NonSubmodular non_submodular = NonSubmodular::kReject;

    /// Nothing to check at present; kept for the common Options contract.
    void validate() const {}
  };

  GraphCut() : GraphCut(Options{}) {}
  explicit GraphCut(Options options);

  std::string name() const override { return "graph-cut"; }
  /// Throws ModelError when a variable has more than two labels, a factor
  /// more than two variables, or (under kReject) a term is not submodular.
  /// Result: iterations = cuts = 1. Without truncation the labelling is a
  /// minimiser: converged = true and lower_bound = the minimum. With
  /// truncation (kTruncate only) converged = false, no lower_bound, and
  /// truncated_terms > 0.
  MapResult solve(const FactorGraph& graph) const override { return run(graph); }
  /// The same without conversion.
  MapResult solve(const PairwiseModel& model) const override { return run(model); }
  /// The same with the buffers of `workspace`; equal results.
  MapResult solve(const PairwiseModel& model, Workspace& workspace) const { return run(model, workspace); }
  /// As solve(), with the truncation report.
  GraphCutResult run(const FactorGraph& graph) const;
  GraphCutResult run(const PairwiseModel& model) const;
  GraphCutResult run(const PairwiseModel& model, Workspace& workspace) const;
  /// solve(graph) keeping the flattened model and a Workspace in `slot` (see
  /// AnyWorkspace): exactly what solve(graph) returns; a repeated solve of
  /// graphs of the same size allocates only its result.
  MapResult solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace pgm
