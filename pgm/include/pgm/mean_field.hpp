#pragma once
// Naive mean field on any factor graph: the fully factorised distribution
// q(x) = prod_v q_v(x_v) that locally maximises the evidence lower bound
//   L(q) = sum_f E_q[log psi_f(x_f)] + sum_v H(q_v) <= log Z,
// by coordinate ascent in variable-index order:
//   q_v(a) proportional to exp( sum_{f containing v} E_{q of the others}[log psi_f | x_v = a] ).
// Each undamped update can only raise L, so the sweeps converge.
//
// The reported log_z is L(q) at the end of the run: a LOWER BOUND on the
// exact log Z for any q (Jensen's inequality), not an estimate of it. Variable
// beliefs are the q_v; factor beliefs the products of the q_v of their scope.
// solve_map labels each variable by the largest q_v (ties: lowest label).
//
// Hard zeros: an entry with -infinity log-potential whose configuration has
// positive mass under q makes the expectation -infinity, so q moves all mass
// away from it; q never puts mass on a label that the current neighbours rule
// out. If every label of a variable is ruled out its q_v is left unchanged and
// that sweep does not count as converged. When the run from Options::init
// ends with L(q) = -infinity (q still puts mass on a zero potential), mean
// field starts again from a point mass on a labelling of non-zero probability
// (found by a search that propagates the zeros, preferring high unary
// log-potentials); from there every update keeps L(q) finite. Only when no
// such labelling is found is the result L = -infinity, always with
// converged = false (a failure, not a bound that has been reached).

#include <string>
#include <string_view>

#include "pgm/inference.hpp"
#include "pgm/map_marginal_solver.hpp"
#include "pgm/workspace.hpp"

namespace pgm {

namespace detail {
struct MeanFieldBuffers;
}  // namespace detail

/// A MeanField object is not changed by solving: one object may solve on
/// several threads at once.
class MeanField : public MapMarginalSolver {
 public:
  /// The buffers of a solve on a factor graph (q, the updates, the scratch of
  /// the expectations), kept from one solve to the next: once they have grown
  /// to a graph's size, a solve given this workspace allocates only its result
  /// (see pgm/workspace.hpp), except for the restart of a run that ended on a
  /// zero potential. One workspace per thread.
  using Workspace = SolverWorkspace<detail::MeanFieldBuffers>;

  /// Starting point of q.
  enum class Init {
    kUnary,    // q_v proportional to exp(sum of v's unary log-potentials)
    kUniform,  // q_v uniform
  };

  struct Options {
    /// Maximum number of sweeps over all variables (>= 1).
    int max_iterations = 1000;
    /// Converged when a sweep changes no q_v(a) by more than this
    /// (probability units, >= 0).
    double tolerance = 1e-9;
    /// Weight of the old q_v in each update, in [0, 1): q = (1 - d) q_new + d q_old.
    /// 0 is plain coordinate ascent (monotone in L); damping can help
    /// oscillating models but loses monotonicity.
    double damping = 0.0;
    /// Starting point of q.
    Init init = Init::kUnary;
    /// Called after every sweep (change = largest change of a q_v(a), energy
    /// = NaN); returning false stops the run (converged = false).
    IterationCallback callback;
    /// Wall-time limit of a solve in seconds (0 or infinity: none; >= 0): the
    /// run stops after the first sweep that ends past it, not converged,
    /// with StopReason::kTimeLimit.
    double max_seconds = 0.0;

    /// Throws OptionsError naming the bad field.
    void validate() const;
  };

  MeanField() : MeanField(Options{}) {}
  explicit MeanField(Options options);

  std::string name() const override { return "mean-field"; }
  /// The argmax labelling of q and its energy; no lower bound on the energy.
  using MapMarginalSolver::solve_map;  // the PairwiseModel overload, through to_factor_graph()
  MapResult solve_map(const FactorGraph& graph) const override;
  /// q as variable and factor beliefs; log_z = the evidence lower bound L(q).
  MarginalResult solve_marginals(const FactorGraph& graph) const override;
  /// The same with the buffers of `workspace`; equal results.
  MapResult solve_map(const FactorGraph& graph, Workspace& workspace) const;
  MarginalResult solve_marginals(const FactorGraph& graph, Workspace& workspace) const;
  /// solve_map(graph) / solve_marginals(graph) with a Workspace kept in
  /// `slot` (see AnyWorkspace): exactly what those return.
  MapResult solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;
  MarginalResult solve_marginals_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

std::string to_string(MeanField::Init init);  // "unary" | "uniform"
/// Parses a name printed by to_string; throws OptionsError listing the names.
MeanField::Init parse_mean_field_init(std::string_view name);

}  // namespace pgm
