// The likelihood with the Bethe approximation (ObjectiveKind::kBethe):
//
//   loss_g(w) = log Z_Bethe,g(w) - s_g(y*; w)
//
// with log Z_Bethe and the beliefs of sum-product loopy belief propagation:
// reweighted BP (detail/reweighted_bp.hpp) with every edge weight 1, warm-
// started from the graph's messages of the previous evaluation. At a BP
// fixed point the Bethe free energy is stationary in the beliefs, so
// d log Z_Bethe / dw is the feature vector expected under the beliefs and the
// gradient has the form of the exact likelihood's (likelihood.cpp) with
// beliefs in place of marginals. On trees and forests BP is exact and so is
// everything here; on graphs with loops the value is the Bethe estimate (not
// a bound) and the gradient is that of the Bethe estimate only to the extent
// BP reached a fixed point (bp_max_iterations, bp_tolerance).

#include <memory>
#include <vector>

#include "detail/graph_objective.hpp"
#include "detail/reweighted_likelihood.hpp"

namespace pgm::detail {

std::unique_ptr<TrainingObjective> make_bethe_likelihood(const CrfModel& model,
                                                         std::span<const LabelledCrfGraph> graphs,
                                                         const ObjectiveOptions& options) {
  const EdgeAppearance every_edge_once = [](int, std::span<const int> first, std::span<const int>) {
    return std::vector<double>(first.size(), 1.0);
  };
  return std::make_unique<ReweightedLikelihood>(model, graphs, options, "bethe", every_edge_once);
}

}  // namespace pgm::detail
