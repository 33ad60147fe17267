#pragma once
// The two small interfaces every inference algorithm of the library sits
// behind: MAP (an assignment and its energy) and marginals (variable and
// factor beliefs, log Z). Each algorithm lives in its own header/source pair,
// takes an Options struct with in-class defaults and a validate() that names
// the bad field, and returns one of the result structs below.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pgm/factor_graph.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm {

/// What an algorithm reports after each iteration (a sweep, a round of
/// messages, a sample). Returning false from the callback stops the run; the
/// result then says converged = false and StopReason::kCallback. The
/// callback sees every iteration the run makes, 1, 2, ..., in order
/// (pgm/run_monitor.hpp).
struct IterationInfo {
  int iteration = 0;    // 1-based
  double change = 0.0;  // algorithm-specific: max message change, energy decrease, ...
  double energy = 0.0;  // current energy where the algorithm has one, else NaN
};
using IterationCallback = std::function<bool(const IterationInfo&)>;

/// How a run ended (RunStats::stop_reason). Only kConverged, kCompleted and
/// kExact come with converged = true; a run cut short by a limit or by the
/// callback is never converged.
enum class StopReason {
  kNone,            // nothing ran (a default-constructed RunStats)
  kConverged,       // the method's convergence test passed
  kIterationLimit,  // the iteration (sweep, step) limit came first
  kTimeLimit,       // the wall-time limit (Options::max_seconds) came first
  kCallback,        // the iteration callback returned false
  kCompleted,       // a method without a convergence test ran its whole schedule (Gibbs)
  kStalled,         // a sweep changed nothing, yet the convergence test failed (mean field: a variable
                    // with every label ruled out)
  kFailed,          // the method found no usable answer (mean field: L(q) = -inf)
  kSinglePass,      // a one-pass method whose answer carries no guarantee (a cut with truncated terms)
  kExact,           // an exact method ended (brute force, junction tree, a cut without truncation)
};
/// "none" | "converged" | "iteration-limit" | "time-limit" | "callback" |
/// "completed" | "stalled" | "failed" | "single-pass" | "exact".
std::string to_string(StopReason r);
/// The reason named as to_string prints it; OptionsError otherwise.
StopReason parse_stop_reason(std::string_view name);
/// Every reason's name, in enum order.
std::vector<std::string_view> stop_reason_names();
/// Whether a run that ended for `r` reports converged = true: kConverged
/// and kExact. A completed schedule (kCompleted) guarantees nothing about
/// convergence, so it is not converged.
constexpr bool is_converged(StopReason r) { return r == StopReason::kConverged || r == StopReason::kExact; }

/// Fields every result carries (filled by the solver's RunMonitor,
/// pgm/run_monitor.hpp).
struct RunStats {
  int iterations = 0;
  bool converged = false;
  double last_change = 0.0;                    // change of the last iteration (see IterationInfo)
  double seconds = 0.0;                        // wall time of solve()
  StopReason stop_reason = StopReason::kNone;  // how the run ended; converged == is_converged(stop_reason)
};

struct MapResult : RunStats {
  Assignment assignment;
  double energy = 0.0;                // -log_score(assignment)
  std::optional<double> lower_bound;  // a proven lower bound on the minimal energy
  /// Pairwise terms that a cut-based method (graph_cut.hpp) replaced by a
  /// submodular upper bound, summed over all its cuts; 0 for every other
  /// method. When it is not 0 the result claims nothing beyond "no worse than
  /// the start": no lower bound, no approximation factor, and graph cut
  /// reports converged = false.
  int truncated_terms = 0;
};

struct MarginalResult : RunStats {
  /// Normalised belief of each variable (cardinality entries).
  std::vector<Eigen::ArrayXd> variable_beliefs;
  /// Normalised belief of each factor, in its table order; empty when the
  /// algorithm does not provide factor beliefs.
  std::vector<Eigen::ArrayXd> factor_beliefs;
  /// Natural log of the partition function (exact, or the method's estimate or
  /// bound); empty when the method has none.
  std::optional<double> log_z;
};

/// The buffers a solver keeps from one solve to the next, behind the
/// interfaces below: the solver's own Workspace (pgm/workspace.hpp, whose
/// contract it keeps) in a WorkspaceSlot. A caller that solves many graphs in
/// a loop keeps one empty slot per solver (and per thread) and passes it to
/// every solve_map_reusing / solve_marginals_reusing of that solver; the
/// solver fills it on the first solve and reuses it after. A slot filled by
/// another kind of solver is emptied and filled anew.
class AnyWorkspace {
 public:
  virtual ~AnyWorkspace() = default;
};
using WorkspaceSlot = std::unique_ptr<AnyWorkspace>;

namespace detail {
/// The workspace of type W held in `slot`; a new one when the slot is empty
/// or holds another type. For the solvers' *_reusing overrides.
template <class W>
W& workspace_in(WorkspaceSlot& slot) {
  struct Held final : AnyWorkspace {
    W workspace;
  };
  auto* held = dynamic_cast<Held*>(slot.get());
  if (held == nullptr) {
    slot = std::make_unique<Held>();
    held = static_cast<Held*>(slot.get());
  }
  return held->workspace;
}
}  // namespace detail

class MapSolver {
 public:
  virtual ~MapSolver() = default;
  virtual std::string name() const = 0;
  virtual MapResult solve(const FactorGraph& graph) const = 0;
  /// The same on a model already in pairwise form. The methods with a pairwise
  /// path (icm, greedy-icm, lbp, trw-s, graph-cut, alpha-expansion,
  /// alpha-beta-swap) solve it without conversion and return what solve() of
  /// model.to_factor_graph() returns (the energy may differ in the last bits:
  /// it is summed in the model's order). This default converts.
  virtual MapResult solve(const PairwiseModel& model) const { return solve(model.to_factor_graph()); }
  /// solve(graph) keeping the solver's buffers in `slot` (see AnyWorkspace):
  /// returns exactly what solve(graph) returns. The junction tree and brute
  /// force keep their buffers there; this default keeps none and calls
  /// solve(graph).
  virtual MapResult solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
    (void)slot;
    return solve(graph);
  }
};

class MarginalSolver {
 public:
  virtual ~MarginalSolver() = default;
  virtual std::string name() const = 0;
  virtual MarginalResult solve(const FactorGraph& graph) const = 0;
  /// solve(graph) keeping the solver's buffers in `slot`, as
  /// MapSolver::solve_map_reusing: exactly what solve(graph) returns; this
  /// default keeps none.
  virtual MarginalResult solve_marginals_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
    (void)slot;
    return solve(graph);
  }
};

}  // namespace pgm
