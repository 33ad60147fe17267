#pragma once
// The machinery shared by the move-making methods (AlphaExpansion,
// AlphaBetaSwap): a move lets every variable that takes part choose between
// two labels, solved exactly (up to truncation) by one binary cut, and taken
// only when it strictly lowers the true energy; sweeps of moves repeat until
// a sweep takes none.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "binary_cut.hpp"
#include "pairwise_energy.hpp"
#include "pgm/graph_cut.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm::detail {

/// The labels a variable chooses between in one move: `zero` for binary 0,
/// `one` for binary 1; zero < 0 leaves the variable out of the move.
struct MoveChoice {
  int zero = -1;
  int one = -1;
};

/// Everything a move-making solve allocates besides its result, kept by
/// MoveMakingSolver::Workspace.
struct MoveMakingBuffers {
  PairwiseEnergy energy;
  std::vector<int> x, node, labels, candidate;
  std::vector<MoveChoice> choice;
  BinaryCut cut;
};

/// The moves on `model` in the buffers of `b`, which it keeps for its
/// lifetime.
class MoveMaker {
 public:
  MoveMaker(const PairwiseModel& model, NonSubmodular policy, GraphCutResult& result, MoveMakingBuffers& b)
      : model_(model),
        energy_(b.energy),
        policy_(policy),
        result_(result),
        x_(b.x),
        node_(b.node),
        choice_(b.choice),
        labels_(b.labels),
        candidate_(b.candidate),
        cut_(b.cut) {
    energy_.assign(model);
    energy_.unary_argmin(x_);
    current_ = energy_.finite_energy(x_);
    node_.assign(static_cast<std::size_t>(model.num_variables()), -1);
    choice_.assign(node_.size(), MoveChoice{});
    // Moves differ in size; the largest possible one is reserved at once so
    // that a workspace serves every model of this size whatever its content.
    cut_.reserve(model.num_variables(), model.num_edges());
    labels_.reserve(node_.size());
  }

  const PairwiseModel& model() const { return model_; }
  const std::vector<int>& labelling() const { return x_; }
  std::vector<int>& labelling() { return x_; }
  /// Energy of the labelling with hard costs in place of +infinity.
  double energy() const { return current_; }

  /// One move: `choose(v, x_v)` gives variable v's MoveChoice. Returns true
  /// when the move lowered the energy and was taken. Under
  /// NonSubmodular::kReject a non-submodular term throws ModelError with
  /// `describe()` (the move) and `violates` (the property the pairwise term
  /// lacks) in its message.
  template <class Choose, class Describe>
  bool move(Choose&& choose, Describe&& describe, const char* violates) {
    const int n = model_.num_variables();
    int num_nodes = 0;
    for (int v = 0; v < n; ++v) {
      const auto vi = static_cast<std::size_t>(v);
      choice_[vi] = choose(v, x_[vi]);
      node_[vi] = choice_[vi].zero >= 0 ? num_nodes++ : -1;
    }
    if (num_nodes == 0) return false;
    BinaryCut& cut = cut_;
    cut.reset(num_nodes);
    for (int v = 0; v < n; ++v) {
      const auto vi = static_cast<std::size_t>(v);
      if (node_[vi] >= 0)
        cut.add_unary(node_[vi], energy_.unary(v)[choice_[vi].zero], energy_.unary(v)[choice_[vi].one]);
    }
    for (int e = 0; e < model_.num_edges(); ++e) {
      const auto& ed = model_.edges()[static_cast<std::size_t>(e)];
      const auto i = static_cast<std::size_t>(ed.i);
      const auto j = static_cast<std::size_t>(ed.j);
      const MoveChoice& ci = choice_[i];
      const MoveChoice& cj = choice_[j];
      if (node_[i] >= 0 && node_[j] >= 0) {
        const double e00 = energy_.pair(e, ci.zero, cj.zero);
        const double e01 = energy_.pair(e, ci.zero, cj.one);
        const double e10 = energy_.pair(e, ci.one, cj.zero);
        const double e11 = energy_.pair(e, ci.one, cj.one);
        if (policy_ == NonSubmodular::kReject && submodularity_excess(e00, e01, e10, e11) > 0.0) {
          throw ModelError(describe() + " is not submodular on edge " + std::to_string(e) + " (variables " +
                           std::to_string(ed.i) + ", " + std::to_string(ed.j) + "); the pairwise term is not " +
                           violates);
        }
        // Truncation must keep the entry the current labelling uses.
        const auto keep = static_cast<BinaryCut::Keep>(2 * (x_[i] == ci.one ? 1 : 0) + (x_[j] == cj.one ? 1 : 0));
        const double raised = cut.add_pairwise(node_[i], node_[j], e00, e01, e10, e11, keep);
        if (raised > 0.0) {
          ++result_.truncated_terms;
          result_.max_truncation = std::max(result_.max_truncation, raised);
        }
      } else if (node_[i] >= 0) {
        cut.add_unary(node_[i], energy_.pair(e, ci.zero, x_[j]), energy_.pair(e, ci.one, x_[j]));
      } else if (node_[j] >= 0) {
        cut.add_unary(node_[j], energy_.pair(e, x_[i], cj.zero), energy_.pair(e, x_[i], cj.one));
      }
    }
    cut.minimise(labels_);
    ++result_.cuts;
    candidate_ = x_;
    for (int v = 0; v < n; ++v) {
      const auto vi = static_cast<std::size_t>(v);
      const int k = node_[vi];
      if (k >= 0) candidate_[vi] = labels_[static_cast<std::size_t>(k)] == 1 ? choice_[vi].one : choice_[vi].zero;
    }
    const double value = energy_.finite_energy(candidate_);
    // Accept only strict decreases of the true (hard-cost) energy, so that
    // truncated moves can never make things worse and the loop terminates.
    if (!(value < current_ - 1e-12 * (1.0 + std::abs(current_)))) return false;
    x_.swap(candidate_);
    current_ = value;
    return true;
  }

 private:
  const PairwiseModel& model_;
  PairwiseEnergy& energy_;
  NonSubmodular policy_;
  GraphCutResult& result_;
  std::vector<int>& x_;
  double current_ = 0.0;
  std::vector<int>& node_;
  std::vector<MoveChoice>& choice_;
  std::vector<int>& labels_;
  std::vector<int>& candidate_;
  BinaryCut& cut_;
};

/// Sweeps from the unary minimum of `model` until one takes no move, at most
/// options.max_sweeps, within options.max_seconds; `sweep(maker)` makes one
/// sweep's moves and returns whether any was taken. Result: iterations =
/// sweeps, converged = a sweep took nothing, energy of the true model.
template <class Sweep>
GraphCutResult run_move_sweeps(const PairwiseModel& model, const MoveMakingOptions& options, Sweep&& sweep,
                               MoveMakingBuffers& buffers) {
  RunMonitor monitor(options.callback, options.max_seconds);
  GraphCutResult result;
  MoveMaker maker(model, options.non_submodular, result, buffers);
  bool converged = false;
  for (int s = 1; s <= options.max_sweeps; ++s) {
    const double sweep_start = maker.energy();
    const bool improved = sweep(maker);
    converged = !improved;
    // The energy after the sweep only when the callback is there to see it.
    const double energy = options.callback ? model.energy(maker.labelling()) : 0.0;
    if (!monitor.iteration({s, sweep_start - maker.energy(), energy}, converged)) break;
  }
  result.assignment.assign(maker.labelling().begin(), maker.labelling().end());
  result.energy = model.energy(result.assignment);
  monitor.finish(result, converged ? StopReason::kConverged : StopReason::kIterationLimit);
  return result;
}

/// The same with buffers of its own.
template <class Sweep>
GraphCutResult run_move_sweeps(const PairwiseModel& model, const MoveMakingOptions& options, Sweep&& sweep) {
  MoveMakingBuffers buffers;
  return run_move_sweeps(model, options, std::forward<Sweep>(sweep), buffers);
}

/// run_move_sweeps on `graph` flattened for `method` (seconds include the
/// flattening).
template <class Sweep>
GraphCutResult run_move_sweeps(const FactorGraph& graph, std::string_view method, const MoveMakingOptions& options,
                               Sweep&& sweep) {
  const Stopwatch watch;
  GraphCutResult result = run_move_sweeps(PairwiseModel::from(graph, method), options, std::forward<Sweep>(sweep));
  result.seconds = watch.seconds();
  return result;
}

}  // namespace pgm::detail
