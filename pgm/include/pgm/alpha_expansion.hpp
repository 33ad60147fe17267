#pragma once
// Alpha-expansion (Boykov, Veksler & Zabih 2001) for pairwise models: each
// move lets every variable either keep its label or switch to one label
// alpha, and the best such move is found by one s-t minimum cut
// (detail of the construction and of non-submodular terms: graph_cut.hpp).
//
// Guarantees. When every pairwise energy is a metric on the labels
// (V(a,b) = 0 iff a = b, symmetric, triangle inequality) every move is
// submodular and the converged labelling x satisfies
//   E(x) <= E_unary(x*) + 2c * E_pairwise(x*)
// for every labelling x*, where c = max V(a,b) / min V(a,b) over a != b
// (c = 1 for Potts terms, hence a factor 2). For non-metric terms the moves
// are truncated (graph_cut.hpp) and the energy still never increases: a move
// is only accepted when it lowers the true energy.

#include <string>
#include <utility>

#include "pgm/graph_cut.hpp"
#include "pgm/inference.hpp"

namespace pgm {

class AlphaExpansion : public MoveMakingSolver {
 public:
  AlphaExpansion() : AlphaExpansion(Options{}) {}
  explicit AlphaExpansion(Options options) : MoveMakingSolver(std::move(options)) {}

  std::string name() const override { return "alpha-expansion"; }
  GraphCutResult run(const FactorGraph& graph) const override;
  GraphCutResult run(const PairwiseModel& model) const override;
  GraphCutResult run(const PairwiseModel& model, Workspace& workspace) const override;
};

}  // namespace pgm
