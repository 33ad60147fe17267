// The likelihood with the Bethe approximation (ObjectiveKind::kBethe):
//
//   loss_g(w) = log Z_Bethe,g(w) - s_g(y*; w)
//
// with log Z_Bethe and the beliefs of sum-product loopy belief propagation.
// At a BP fixed point the Bethe free energy is stationary in the beliefs, so
// d log Z_Bethe / dw is the feature vector expected under the beliefs and the
// gradient has the form of the exact likelihood's (likelihood.cpp) with
// beliefs in place of marginals. On trees and forests BP is exact and so is
// everything here; on graphs with loops the value is the Bethe estimate and
// the gradient is that of the Bethe estimate only to the extent BP reached a
// fixed point (bp_max_iterations, bp_tolerance).

#include <memory>
#include <string>

#include "detail/graph_objective.hpp"
#include "pgm/loopy_bp.hpp"

namespace pgm::detail {

namespace {

LoopyBpOptions sum_product(const ObjectiveOptions& o) {
  LoopyBpOptions bp;
  bp.semiring = BpSemiring::kSumProduct;
  bp.max_iterations = o.bp_max_iterations;
  bp.tolerance = o.bp_tolerance;
  bp.damping = o.bp_damping;
  return bp;
}

class BetheLikelihood final : public GraphObjective {
 public:
  BetheLikelihood(const CrfModel& model, std::span<const LabelledCrfGraph> graphs, const ObjectiveOptions& options)
      : GraphObjective(model, graphs, options, "bethe"), bp_(sum_product(options)) {
    if (!options.class_weights.empty())
      throw OptionsError(
          "ObjectiveOptions.class_weights: not defined for the bethe objective (-log P(y | x) of a whole graph "
          "does not split into node terms); use the pseudo-likelihood or max-margin objective for class weights");
  }

 private:
  double graph_loss(int g, const GraphScores& scores, std::span<double> gradient) const override {
    if (num_nodes(g) == 0) return 0.0;
    const MarginalResult r = bp_.solve_marginals(factor_graph(g, scores));
    const double loss = r.log_z.value() - truth_score(g, scores);
    if (!gradient.empty()) add_expected_minus_truth(g, r, gradient);
    return loss;
  }

  LoopyBp bp_;
};

}  // namespace

std::unique_ptr<TrainingObjective> make_bethe_likelihood(const CrfModel& model,
                                                         std::span<const LabelledCrfGraph> graphs,
                                                         const ObjectiveOptions& options) {
  return std::make_unique<BetheLikelihood>(model, graphs, options);
}

}  // namespace pgm::detail
