#include "pgm/alpha_expansion.hpp"

#include <string>

#include "detail/move_making.hpp"
#include "detail/workspace.hpp"

namespace pgm {

namespace {

bool sweep(detail::MoveMaker& maker) {
  bool improved = false;
  for (int alpha = 0; alpha < maker.model().max_cardinality(); ++alpha) {
    // Every variable that can take alpha and does not have it: 0 keeps its
    // label, 1 switches to alpha.
    const auto choose = [&](int v, int xv) {
      return maker.model().cardinality(v) > alpha && xv != alpha ? detail::MoveChoice{xv, alpha} : detail::MoveChoice{};
    };
    const auto describe = [&] { return "alpha-expansion: the move to label " + std::to_string(alpha); };
    improved = maker.move(choose, describe, "a metric") || improved;
  }
  return improved;
}

}  // namespace

GraphCutResult AlphaExpansion::run(const FactorGraph& graph) const {
  return detail::run_move_sweeps(graph, "alpha-expansion", options(), sweep);
}

GraphCutResult AlphaExpansion::run(const PairwiseModel& model) const {
  return detail::run_move_sweeps(model, options(), sweep);
}

GraphCutResult AlphaExpansion::run(const PairwiseModel& model, Workspace& workspace) const {
  return detail::run_move_sweeps(model, options(), sweep, detail::buffers_of(workspace));
}

}  // namespace pgm
