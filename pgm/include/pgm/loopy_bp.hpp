#pragma once
// Loopy belief propagation on factor graphs (Pearl; Kschischang, Frey and
// Loeliger 2001; Yedidia, Freeman and Weiss 2005 for the Bethe free energy).
//
// Sum-product gives variable and factor beliefs and the Bethe estimate of
// log Z; max-product gives max-marginals, from which a MAP assignment is
// decoded. Both are exact on trees and forests once converged. On graphs with
// loops BP may not converge: the result then says converged = false with the
// change of the last iteration, and the beliefs of the last iteration.
//
// Messages are factor-to-variable messages, each normalised (sum 1 for
// sum-product, maximum 1 for max-product). The "change" of an iteration is the
// largest absolute difference of a normalised message entry between its old
// and new value (probability scale, so it lies in [0, 1]).
//
// Two implementations with the same fixed points:
//  - any factor graph: messages in the log domain;
//  - the pairwise fast path (arity <= 2, used automatically unless disabled):
//    CSR adjacency, contiguous message arrays, no allocation per iteration,
//    messages as rescaled probabilities against exp-tables of the
//    log-potentials. Entries more than ~1e-300 below the largest entry of the
//    same message flush to zero there; a table whose finite log-potentials span
//    more than 700 nats sends the graph to the log-domain path instead.
// Hard zeros (-inf log-potentials) are handled in both; a message that would be
// all zero (a contradiction) is replaced by the uniform message, so no NaN
// appears; log Z is then -inf where the beliefs say so.
//
// MAP decoding (Options::semiring max-product): variables are fixed one at a
// time in breadth-first order from the lowest unfixed index, each to the label
// maximising its max-marginal conditioned on the already fixed variables of its
// factors (ties: the lowest label). On a tree with converged messages this is
// an exact MAP even when several exist; on loopy graphs it is a consistent
// assignment, not necessarily optimal.

#include <optional>
#include <string>
#include <string_view>

#include "pgm/inference.hpp"
#include "pgm/map_marginal_solver.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/workspace.hpp"

namespace pgm {

namespace detail {
struct BpBuffers;
}  // namespace detail

/// Order of message updates.
enum class BpSchedule {
  kParallel,    // flooding: every message from the previous iteration's messages
  kSequential,  // fixed order (variables / factors by index), each update sees the latest messages
  kResidual,    // always the message with the largest pending change (Elidan et al. 2006)
};

enum class BpSemiring {
  kSumProduct,  // marginals and Bethe log Z
  kMaxProduct,  // max-marginals and MAP
};

std::string to_string(BpSchedule s);
BpSchedule parse_bp_schedule(std::string_view s);  // "parallel" | "sequential" | "residual"
std::string to_string(BpSemiring s);
BpSemiring parse_bp_semiring(std::string_view s);  // "sum" | "max"

struct LoopyBpOptions {
  BpSchedule schedule = BpSchedule::kSequential;
  /// Empty: sum-product for solve_marginals, max-product for solve_map.
  std::optional<BpSemiring> semiring;
  /// Weight of the old message in each update, in [0, 1): new = (1 - d) * computed + d * old,
  /// mixed on the probability scale. 0 is undamped.
  double damping = 0.0;
  /// Converged when an iteration changes no message entry by more than this (> 0
  /// or 0 to always run max_iterations).
  double tolerance = 1e-9;
  /// Upper limit on iterations (>= 1). One iteration updates every message once
  /// (for the residual schedule: as many single updates as there are messages).
  int max_iterations = 1000;
  /// Use the pairwise fast path when the graph allows it.
  bool pairwise_fast_path = true;
  /// Called after every iteration with its number and change (energy is NaN);
  /// false stops the run (converged = false).
  IterationCallback callback;
  /// Wall-time limit of a solve in seconds (0 or infinity: none; >= 0): the
  /// run stops after the first iteration that ends past it, not converged,
  /// with StopReason::kTimeLimit.
  double max_seconds = 0.0;

  /// Throws OptionsError naming the bad field.
  void validate() const;
};

/// A LoopyBp object is not changed by solving: one object may solve on several
/// threads at once. The buffers of a solve are its own, or those of the
/// Workspace it is given.
class LoopyBp : public MapMarginalSolver {
 public:
  using Options = LoopyBpOptions;

  /// The buffers of the pairwise fast path (messages, exp-tables, incidence
  /// arrays, cavities, the residual heap), kept from one solve to the next.
  /// Once they have grown to a model's size, a solve given this workspace
  /// allocates only its result, instead of allocating and freeing every buffer
  /// per solve (the MAP decoding's search keeps its state here too). A solve writes
  /// into the workspace: one workspace per thread. Results do not depend on
  /// what the workspace held before.
  using Workspace = SolverWorkspace<detail::BpBuffers>;

  explicit LoopyBp(Options options = {});

  std::string name() const override { return "lbp"; }
  MapResult solve_map(const FactorGraph& graph) const override;
  MarginalResult solve_marginals(const FactorGraph& graph) const override;

  /// The pairwise fast path on an already flattened model (no conversion).
  /// Factor beliefs are per edge of the model (edge table order), log Z
  /// includes constant(). When the fast path is disabled
  /// (Options::pairwise_fast_path) or the model does not fit it (a table
  /// spanning more than 700 nats), the model goes to the log-domain path
  /// through to_factor_graph(); solve_map then returns what solve_map of
  /// to_factor_graph() returns.
  MapResult solve_map(const PairwiseModel& model) const override;
  MarginalResult solve_marginals(const PairwiseModel& model) const;
  /// The same with the buffers of `workspace` (see Workspace); equal results.
  MapResult solve_map(const PairwiseModel& model, Workspace& workspace) const;
  MarginalResult solve_marginals(const PairwiseModel& model, Workspace& workspace) const;
  /// solve_map(graph) / solve_marginals(graph) keeping the flattened model and
  /// a Workspace in `slot` (see AnyWorkspace): exactly what those return; a
  /// repeated solve of pairwise graphs of the same size allocates only its
  /// result. Graphs off the fast path are solved as without a slot.
  MapResult solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;
  MarginalResult solve_marginals_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace pgm
