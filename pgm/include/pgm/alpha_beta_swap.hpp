#pragma once
// Alpha-beta swap (Boykov, Veksler & Zabih 2001) for pairwise models: each
// move lets the variables currently labelled alpha or beta exchange these two
// labels freely, and the best such move is found by one s-t minimum cut
// (construction and non-submodular terms: graph_cut.hpp).
//
// Guarantees. When every pairwise energy is a semi-metric (V(a,b) = V(b,a) >=
// 0, zero iff a = b) every move is submodular, and the converged labelling
// is a local minimum with respect to all swap moves: no swap of any pair of
// labels lowers the energy. There is no approximation factor. For other
// terms the moves are truncated (graph_cut.hpp) and the energy still never
// increases: a move is only accepted when it lowers the true energy.

#include <string>
#include <utility>

#include "pgm/graph_cut.hpp"
#include "pgm/inference.hpp"

namespace pgm {

class AlphaBetaSwap : public MoveMakingSolver {
 public:
  AlphaBetaSwap() : AlphaBetaSwap(Options{}) {}
  explicit AlphaBetaSwap(Options options) : MoveMakingSolver(std::move(options)) {}

  std::string name() const override { return "alpha-beta-swap"; }
  GraphCutResult run(const FactorGraph& graph) const override;
  GraphCutResult run(const PairwiseModel& model) const override;
  GraphCutResult run(const PairwiseModel& model, Workspace& workspace) const override;
};

}  // namespace pgm
