#pragma once
// Iterated conditional modes (Besag 1986): sweep over the variables, giving
// each the label that maximises the log-score with all other variables fixed.
// A label changes only when it strictly improves the score, so the energy
// never increases and the run ends no worse than its start. A run stops when
// a whole sweep changes nothing (converged: a local optimum with respect to
// every single-variable change) or after max_sweeps.

#include <cstdint>
#include <string>
#include <string_view>

#include "pgm/inference.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/workspace.hpp"

namespace pgm {

/// Order in which a sweep visits the variables.
enum class IcmOrder {
  kIndex,   // 0, 1, ..., n-1
  kRandom,  // a fresh seeded random permutation for every sweep
};

/// Where a local search starts.
enum class IcmStart {
  kUnaryMaximum,  // every variable at the label of its largest summed unary log-potential
  kGiven,         // Options::initial
  kRandom,        // seeded uniform random labels
};

std::string to_string(IcmOrder o);
IcmOrder parse_icm_order(std::string_view s);  // "index" | "random"; OptionsError otherwise
std::string to_string(IcmStart s);
IcmStart parse_icm_start(std::string_view s);  // "unary" | "given" | "random"; OptionsError otherwise

struct IcmOptions {
  IcmOrder order = IcmOrder::kIndex;
  IcmStart start = IcmStart::kUnaryMaximum;
  /// The start when start == kGiven: one label per variable of the graph solved.
  Assignment initial;
  /// Upper limit on sweeps per run (>= 1).
  int max_sweeps = 1000;
  /// Additional runs from seeded random starts (>= 0); the run with the lowest
  /// final energy is returned (the first run on ties).
  int restarts = 0;
  /// Seeds the random orders and random starts; equal seeds give equal results.
  std::uint64_t seed = 1;
  /// Called after every sweep of every run with the sweep number (counted over
  /// all runs), the energy decrease of the sweep and the energy after it.
  /// Returning false ends the whole solve; the best run so far is returned with
  /// converged = false.
  IterationCallback callback;
  /// Wall-time limit of the whole solve (all runs) in seconds (0 or infinity: none; >= 0): the
  /// run stops after the first iteration that ends past it, not converged,
  /// with StopReason::kTimeLimit.
  double max_seconds = 0.0;

  /// Throws OptionsError naming the bad field.
  void validate() const;
};

namespace detail {
struct IcmBuffers;
}  // namespace detail

/// An Icm object is not changed by solving: one object may solve on several
/// threads at once. The buffers of a solve are its own, or those of the
/// Workspace it is given.
class Icm : public MapSolver {
 public:
  using Options = IcmOptions;

  /// The buffers of a pairwise solve (labels, dirty flags, the random order
  /// and engine), kept from one solve to the next: once they have grown to a
  /// model's size, a solve given this workspace allocates only its result. A
  /// solve writes into the workspace: one workspace per thread. Results do not
  /// depend on what the workspace held before.
  using Workspace = SolverWorkspace<detail::IcmBuffers>;

  explicit Icm(Options options = {});

  std::string name() const override { return "icm"; }
  /// Any factor graph; a pairwise graph goes through PairwiseModel. Throws
  /// ModelError when a given start does not fit the graph.
  MapResult solve(const FactorGraph& graph) const override;
  /// The pairwise fast path on an already flattened model (no per-call
  /// flattening: the fastest entry point when one model is solved many times).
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
