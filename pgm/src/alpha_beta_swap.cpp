#include "pgm/alpha_beta_swap.hpp"

#include <string>

#include "detail/move_making.hpp"
#include "detail/workspace.hpp"

namespace pgm {

namespace {

bool sweep(detail::MoveMaker& maker) {
  bool improved = false;
  const int k_max = maker.model().max_cardinality();
  for (int alpha = 0; alpha < k_max; ++alpha) {
    for (int beta = alpha + 1; beta < k_max; ++beta) {
      // Every variable labelled alpha or beta that can take both: 0 means
      // alpha, 1 means beta.
      const auto choose = [&](int v, int xv) {
        return (xv == alpha || xv == beta) && maker.model().cardinality(v) > beta ? detail::MoveChoice{alpha, beta}
                                                                                  : detail::MoveChoice{};
      };
      const auto describe = [&] {
        return "alpha-beta-swap: the swap of labels " + std::to_string(alpha) + " and " + std::to_string(beta);
      };
      improved = maker.move(choose, describe, "a semi-metric") || improved;
    }
  }
  return improved;
}

}  // namespace

GraphCutResult AlphaBetaSwap::run(const FactorGraph& graph) const {
  return detail::run_move_sweeps(graph, "alpha-beta-swap", options(), sweep);
}

GraphCutResult AlphaBetaSwap::run(const PairwiseModel& model) const {
  return detail::run_move_sweeps(model, options(), sweep);
}

GraphCutResult AlphaBetaSwap::run(const PairwiseModel& model, Workspace& workspace) const {
  return detail::run_move_sweeps(model, options(), sweep, detail::buffers_of(workspace));
}

}  // namespace pgm
