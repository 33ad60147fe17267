#include "pgm/graph_cut.hpp"

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "detail/binary_cut.hpp"
#include "detail/flattened_workspace.hpp"
#include "detail/move_making.hpp"
#include "detail/pairwise_energy.hpp"
#include "detail/workspace.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

namespace {

constexpr EnumName<NonSubmodular> kNonSubmodularNames[] = {{NonSubmodular::kTruncate, "truncate"},
                                                           {NonSubmodular::kReject, "reject"}};

}  // namespace

std::string to_string(NonSubmodular t) { return std::string(name_of(kNonSubmodularNames, t, "truncate")); }

NonSubmodular parse_non_submodular(std::string_view name) {
  return parse_name<OptionsError>(kNonSubmodularNames, name, "non_submodular", kExpectedGotMessage);
}

void MoveMakingOptions::validate() const {
  if (max_sweeps < 1) throw OptionsError("max_sweeps must be at least 1, got " + std::to_string(max_sweeps));
  validate_max_seconds(max_seconds);
}

// Everything a graph-cut solve allocates besides its result, kept by
// GraphCut::Workspace.
struct detail::GraphCutBuffers {
  PairwiseEnergy energy;
  std::vector<int> node, labels;
  BinaryCut cut;
};

template class SolverWorkspace<detail::GraphCutBuffers>;
// Both move makers share one workspace type.
template class SolverWorkspace<detail::MoveMakingBuffers>;

GraphCut::GraphCut(Options options) : options_(options) { options_.validate(); }

GraphCutResult GraphCut::run(const FactorGraph& graph) const {
  const Stopwatch watch;
  GraphCutResult result = run(PairwiseModel::from(graph, "graph-cut"));
  result.seconds = watch.seconds();
  return result;
}

GraphCutResult GraphCut::run(const PairwiseModel& model) const {
  Workspace workspace;
  return run(model, workspace);
}

GraphCutResult GraphCut::run(const PairwiseModel& model, Workspace& workspace) const {
  const Stopwatch watch;
  detail::GraphCutBuffers& b = detail::buffers_of(workspace);
  const int n = model.num_variables();
  for (int v = 0; v < n; ++v) {
    if (model.cardinality(v) > 2) {
      throw ModelError("graph-cut needs binary variables; variable " + std::to_string(v) + " has " +
                       std::to_string(model.cardinality(v)) + " labels");
    }
  }
  b.energy.assign(model);
  const detail::PairwiseEnergy& energy = b.energy;

  // Variables with one label are fixed; their edges become unary terms.
  std::vector<int>& node = b.node;
  node.assign(static_cast<std::size_t>(n), -1);
  int num_nodes = 0;
  for (int v = 0; v < n; ++v) {
    if (model.cardinality(v) == 2) node[static_cast<std::size_t>(v)] = num_nodes++;
  }
  detail::BinaryCut& cut = b.cut;
  cut.reserve(num_nodes, model.num_edges());  // the arcs depend on the content
  cut.reset(num_nodes);
  GraphCutResult result;
  for (int v = 0; v < n; ++v) {
    const int k = node[static_cast<std::size_t>(v)];
    const double* u = energy.unary(v);
    if (k >= 0) {
      cut.add_unary(k, u[0], u[1]);
    } else {
      cut.add_constant(u[0]);
    }
  }
  for (int e = 0; e < model.num_edges(); ++e) {
    const auto& ed = model.edges()[static_cast<std::size_t>(e)];
    const int ni = node[static_cast<std::size_t>(ed.i)];
    const int nj = node[static_cast<std::size_t>(ed.j)];
    if (ni >= 0 && nj >= 0) {
      const double e00 = energy.pair(e, 0, 0);
      const double e01 = energy.pair(e, 0, 1);
      const double e10 = energy.pair(e, 1, 0);
      const double e11 = energy.pair(e, 1, 1);
      if (options_.non_submodular == NonSubmodular::kReject && detail::submodularity_excess(e00, e01, e10, e11) > 0.0) {
        throw ModelError("graph-cut: the pairwise term of edge " + std::to_string(e) + " (variables " +
                         std::to_string(ed.i) + ", " + std::to_string(ed.j) +
                         ") is not submodular: E(0,0) + E(1,1) > E(0,1) + E(1,0) by " +
                         std::to_string(e00 + e11 - e01 - e10) +
                         "; graph cut solves only submodular models exactly (non_submodular=truncate gives an "
                         "upper-bound labelling without optimality)");
      }
      const double raised = cut.add_pairwise(ni, nj, e00, e01, e10, e11);
      if (raised > 0.0) {
        ++result.truncated_terms;
        result.max_truncation = std::max(result.max_truncation, raised);
      }
    } else if (ni >= 0) {
      cut.add_unary(ni, energy.pair(e, 0, 0), energy.pair(e, 1, 0));
    } else if (nj >= 0) {
      cut.add_unary(nj, energy.pair(e, 0, 0), energy.pair(e, 0, 1));
    } else {
      cut.add_constant(energy.pair(e, 0, 0));
    }
  }
  std::vector<int>& labels = b.labels;
  const double value = cut.minimise(labels);
  result.assignment.assign(static_cast<std::size_t>(n), 0);
  for (int v = 0; v < n; ++v) {
    const int k = node[static_cast<std::size_t>(v)];
    if (k >= 0) result.assignment[static_cast<std::size_t>(v)] = labels[static_cast<std::size_t>(k)];
  }
  result.energy = model.energy(result.assignment);
  if (result.truncated_terms == 0) result.lower_bound = std::min(value - model.constant(), result.energy);
  result.cuts = 1;
  // The cut minimises the truncated energy, not the model's: no claim of an
  // exact (converged) solution then.
  finish_single_pass(result, watch, result.truncated_terms == 0 ? StopReason::kExact : StopReason::kSinglePass);
  return result;
}

MapResult GraphCut::solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return detail::solve_flattened<Workspace>(
      graph, slot, "graph-cut", [&](const PairwiseModel& m, Workspace& workspace) { return run(m, workspace); });
}

MapResult MoveMakingSolver::solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return detail::solve_flattened<Workspace>(
      graph, slot, name(), [&](const PairwiseModel& m, Workspace& workspace) { return run(m, workspace); });
}

}  // namespace pgm
