// The exact conditional likelihood objective (ObjectiveKind::kLikelihood):
//
//   loss_g(w) = log Z_g(w) - s_g(y*; w)
//
// with log Z and the node and edge marginals from the junction tree. The
// gradient of log Z is the expected feature vector under P(Y | x; w), so
//
//   d loss_g / dw = E_P[phi(Y, x)] - phi(y*, x),
//
// unary part per node i and class l: (p_i(l) - [l = y*_i]) m_i(l) f_i, with
// m_i(l) = c_i(l) in the confidence-scaled mode and 1 otherwise; pairwise
// part per edge (i, j) and class pair (a, b): (p_ij(a, b) - [a = y*_i, b = y*_j]) g_ij
// into the dense table, folded onto the free weights through the tie map.

#include <memory>
#include <string>
#include <vector>

#include "detail/graph_objective.hpp"
#include "pgm/inference_error.hpp"
#include "pgm/junction_tree.hpp"

namespace pgm::detail {

namespace {

class Likelihood final : public GraphObjective {
 public:
  Likelihood(const CrfModel& model, std::span<const LabelledCrfGraph> graphs, const ObjectiveOptions& options)
      : GraphObjective(model, graphs, options, "likelihood") {
    if (!options.class_weights.empty())
      throw OptionsError(
          "ObjectiveOptions.class_weights: not defined for the likelihood objective (-log P(y | x) of a whole graph "
          "does not split into node terms); use the pseudo-likelihood or max-margin objective for class weights");
    // The elimination order depends on the structure only: chosen once here
    // (min-fill), which also checks every graph against the clique limit.
    JunctionTreeOptions jo;
    jo.max_clique_states = options.max_clique_states;
    const JunctionTree jt(jo);
    orders_.reserve(static_cast<std::size_t>(num_graphs()));
    for (int g = 0; g < num_graphs(); ++g) {
      try {
        orders_.push_back(jt.structure(structure_graph(g)).elimination_order);
      } catch (const InferenceError& err) {
        throw ModelError(name() + ": " + graph_name(g) + " (" + std::to_string(num_nodes(g)) + " nodes, " +
                         std::to_string(num_edges(g)) + " edges): " + err.what() +
                         ". Use the 'trw' or 'bethe' objective for graphs this wide (or raise "
                         "ObjectiveOptions.max_clique_states, currently " +
                         std::to_string(options.max_clique_states) + ")");
      }
    }
  }

 private:
  double graph_loss(int g, const GraphScores& scores, std::span<double> gradient) const override {
    if (num_nodes(g) == 0) return 0.0;
    JunctionTreeOptions jo;
    jo.heuristic = EliminationHeuristic::kGiven;
    jo.elimination_order = orders_[static_cast<std::size_t>(g)];
    jo.max_clique_states = options().max_clique_states;
    jo.factor_beliefs = !gradient.empty();
    const MarginalResult r = JunctionTree(std::move(jo)).solve_marginals(factor_graph(g, scores));
    const double loss = r.log_z.value() - truth_score(g, scores);
    if (!gradient.empty()) add_expected_minus_truth(g, r, gradient);
    return loss;
  }

  std::vector<std::vector<VarIndex>> orders_;
};

}  // namespace

std::unique_ptr<TrainingObjective> make_likelihood(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                   const ObjectiveOptions& options) {
  return std::make_unique<Likelihood>(model, graphs, options);
}

}  // namespace pgm::detail
