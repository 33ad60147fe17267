// The structured hinge loss (ObjectiveKind::kMaxMargin; margin rescaling,
// Taskar et al. 2003, Tsochantaridis et al. 2005) with the class-weighted
// Hamming loss Delta(y, y*) = sum_i c(y*_i) [y_i != y*_i]:
//
//   loss_g(w) = max_y [Delta(y, y*) + s_g(y; w) - s_g(y*; w)]  >= 0
//
// The maximiser y^ is the MAP of the loss-augmented model: the graph's own
// factor graph with c(y*_i) added to the unary log-potential of every label
// of node i other than y*_i. A subgradient is phi(y^, x) - phi(y*, x). When
// the solver is not exact (anything but junction-tree / brute-force) the
// value is a lower bound of the hinge loss and the subgradient that of the
// bound; a solver result scoring below y* itself is replaced by y* (loss 0,
// subgradient 0), since y* is always a candidate.

#include <memory>
#include <string>
#include <vector>

#include "detail/graph_objective.hpp"
#include "pgm/inference_error.hpp"
#include "pgm/junction_tree.hpp"
#include "pgm/methods.hpp"

namespace pgm::detail {

namespace {

class MaxMargin final : public GraphObjective {
 public:
  MaxMargin(const CrfModel& model, std::span<const LabelledCrfGraph> graphs, const ObjectiveOptions& options)
      : GraphObjective(model, graphs, options, "max-margin"), method_(parse_method(options.loss_augmented_method)) {
    if (!supports_map(method_))
      throw OptionsError("ObjectiveOptions.loss_augmented_method: '" + options.loss_augmented_method +
                         "' does not compute MAP assignments");
    if (method_ != Method::kJunctionTree) {
      solver_ = make_map_solver(method_);
      return;
    }
    // The junction tree with the elimination order chosen once per graph (it
    // depends on the structure only), which also checks the clique limit.
    JunctionTreeOptions jo;
    jo.max_clique_states = options.max_clique_states;
    const JunctionTree jt(jo);
    orders_.reserve(static_cast<std::size_t>(num_graphs()));
    for (int g = 0; g < num_graphs(); ++g) {
      try {
        orders_.push_back(jt.structure(structure_graph(g)).elimination_order);
      } catch (const InferenceError& err) {
        throw ModelError(name() + ": " + graph_name(g) + " (" + std::to_string(num_nodes(g)) + " nodes, " +
                         std::to_string(num_edges(g)) + " edges), loss-augmented MAP: " + err.what() +
                         ". Set ObjectiveOptions.loss_augmented_method to an approximate MAP method (e.g. trw-s) "
                         "for graphs this wide (or raise ObjectiveOptions.max_clique_states, currently " +
                         std::to_string(options.max_clique_states) + ")");
      }
    }
  }

  bool smooth() const override { return false; }

 private:
  double graph_loss(int g, const GraphScores& scores, std::span<double> gradient) const override {
    const int n = num_nodes(g);
    if (n == 0) return 0.0;
    std::vector<double> bonus(scores.unary.size(), 0.0);
    for (int i = 0; i < n; ++i) {
      const std::int64_t off = unary_offset(g, i);
      for (int l = 0; l < num_classes(g, i); ++l)
        if (l != label(g, i)) bonus[static_cast<std::size_t>(off + l)] = class_weight(g, i);
    }
    const FactorGraph fg = factor_graph(g, scores, bonus);
    Assignment y;
    if (solver_) {
      y = solver_->solve(fg).assignment;
    } else {
      JunctionTreeOptions jo;
      jo.heuristic = EliminationHeuristic::kGiven;
      jo.elimination_order = orders_[static_cast<std::size_t>(g)];
      jo.max_clique_states = options().max_clique_states;
      y = JunctionTree(std::move(jo)).solve_map(fg).assignment;
    }
    double delta = 0.0;
    for (int i = 0; i < n; ++i)
      if (y[static_cast<std::size_t>(i)] != label(g, i)) delta += class_weight(g, i);
    if (delta == 0.0) return 0.0;  // y^ = y*
    const double loss = delta + score(g, scores, y) - truth_score(g, scores);
    if (!(loss > 0.0)) return 0.0;  // an inexact solver found something worse than y*
    if (!gradient.empty()) add_features_minus_truth(g, y, gradient);
    return loss;
  }

  Method method_;
  std::unique_ptr<MapSolver> solver_;          // every method but the junction tree
  std::vector<std::vector<VarIndex>> orders_;  // junction tree: elimination order per graph
};

}  // namespace

std::unique_ptr<TrainingObjective> make_max_margin(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                   const ObjectiveOptions& options) {
  return std::make_unique<MaxMargin>(model, graphs, options);
}

}  // namespace pgm::detail
