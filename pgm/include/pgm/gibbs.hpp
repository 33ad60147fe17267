#pragma once
// Gibbs sampling (Geman & Geman 1984) on any factor graph: systematic-scan
// sweeps that redraw each variable in index order from its conditional given
// all others, p(x_v = a | rest) proportional to exp(sum of the log-potentials of
// v's factors). Seeded: the same options and graph give the same samples.
//
// Estimates. After `burn_in` sweeps, the state at the end of every
// `thinning`-th sweep is a sample, until `num_samples` are collected.
//  - Variable marginals: with rao_blackwell, the average over samples of the
//    conditional distribution p(x_v | rest) computed while v was redrawn in
//    that sweep (lower variance than counting); otherwise label frequencies.
//  - Factor marginals: frequencies of the factor's joint labels.
//  - MAP: the lowest-energy state at the end of any sweep, burn-in included.
// The marginals converge to the exact ones as num_samples grows whenever the
// chain is ergodic (every variable's conditionals positive); their standard
// error is about sqrt(p (1 - p) / N_eff), N_eff <= num_samples depending on
// the autocorrelation of the chain. No estimate of log Z is given.
//
// Hard zeros: the chain starts from a uniformly random state; a variable whose
// conditional is zero everywhere (its neighbours contradict each other) draws
// uniformly, so the chain can walk out of impossible states.

#include <cstdint>
#include <string>

#include "pgm/inference.hpp"
#include "pgm/map_marginal_solver.hpp"
#include "pgm/workspace.hpp"

namespace pgm {

namespace detail {
struct GibbsBuffers;
}  // namespace detail

/// A Gibbs object is not changed by solving: one object may solve on several
/// threads at once.
class Gibbs : public MapMarginalSolver {
 public:
  /// The buffers of a run (the state, the best state, the conditionals and,
  /// for solve_map, the sample counts), kept from one solve to the next: once
  /// they have grown to a graph's size, a solve given this workspace
  /// allocates only its result (see pgm/workspace.hpp). One workspace per
  /// thread.
  using Workspace = SolverWorkspace<detail::GibbsBuffers>;

  struct Options {
    /// Seed of the pseudo-random generator (64-bit Mersenne twister).
    std::uint64_t seed = 0;
    /// Sweeps discarded before the first sample (>= 0).
    int burn_in = 100;
    /// Number of samples collected (>= 1).
    int num_samples = 1000;
    /// Sweeps per collected sample (>= 1; 1 keeps every sweep).
    int thinning = 1;
    /// Estimate variable marginals from the conditionals (true) or from label
    /// counts (false).
    bool rao_blackwell = true;
    /// Called after every sweep (change = NaN, energy = energy of the current
    /// state); returning false stops the run (converged = false).
    IterationCallback callback;
    /// Wall-time limit of a solve in seconds (0 or infinity: none; >= 0): the
    /// run stops after the first sweep that ends past it, not converged,
    /// with StopReason::kTimeLimit.
    double max_seconds = 0.0;

    /// Throws OptionsError naming the bad field.
    void validate() const;
  };

  Gibbs() : Gibbs(Options{}) {}
  explicit Gibbs(Options options);

  std::string name() const override { return "gibbs"; }
  /// The best sample seen. iterations = sweeps run; a run of every sweep
  /// stops with StopReason::kCompleted and converged = false (Gibbs has no
  /// convergence test, so nothing says the chain has mixed); no lower bound.
  using MapMarginalSolver::solve_map;  // the PairwiseModel overload, through to_factor_graph()
  MapResult solve_map(const FactorGraph& graph) const override;
  /// Sample estimates of variable and factor marginals; log_z is empty.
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
  void sample(const FactorGraph& graph, detail::GibbsBuffers& run) const;

  Options options_;
};

}  // namespace pgm
