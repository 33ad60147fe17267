// The likelihood with the tree-reweighted upper bound on log Z
// (ObjectiveKind::kTrw; Wainwright, Jaakkola and Willsky 2005; as a training
// objective, Wainwright 2006, "Estimating the wrong graphical model"):
//
//   loss_g(w) = A_rho,g(w) - s_g(y*; w)  >=  log Z_g(w) - s_g(y*; w)
//
// with A_rho = max over the local polytope of <mu, theta> + sum_i H(mu_i) -
// sum_e rho_e I_e(mu_e), found by tree-reweighted BP (detail/reweighted_bp.hpp).
// For edge weights rho in the spanning-tree polytope A_rho is a convex upper
// bound on log Z, jointly convex in the log-potentials and hence in the
// weights (which enter them linearly), and its gradient is the maximiser's
// feature expectation: loss_g is convex, d loss_g / dw = E_mu[phi] - phi(y*).
// With every spanning tree weighted (as below) the reweighted entropy is
// strictly concave, so the fixed point is unique and the warm start changes
// where message passing starts, not where it ends. Clamping
// (ObjectiveOptions::bp_clamped_variables, detail/reweighted_likelihood.hpp)
// keeps the bound and the convexity.
//
// The weights are those of the uniform distribution over the spanning trees
// of each connected component (uniform_spanning_tree_appearance): bridges
// get rho = 1; on trees and forests every rho is 1, A_rho = log Z and the
// objective equals the exact likelihood.

#include <memory>

#include "detail/graph_objective.hpp"
#include "detail/reweighted_likelihood.hpp"

namespace pgm::detail {

std::unique_ptr<TrainingObjective> make_trw_likelihood(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                       const ObjectiveOptions& options) {
  return std::make_unique<ReweightedLikelihood>(model, graphs, options, "trw", uniform_spanning_tree_appearance);
}

}  // namespace pgm::detail
