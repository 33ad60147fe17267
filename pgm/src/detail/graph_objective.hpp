#pragma once
// What the whole-graph training objectives (likelihood, Bethe, TRW, max-margin)
// share: the training graphs packed once (standardised features, confidence
// terms, labels, CSR offsets per graph), the log-potentials of one graph at
// given weights, the features of an assignment or of a set of marginals as a
// gradient, and an evaluate() that runs the per-graph losses in fixed blocks
// on worker threads, sums the blocks in block order (so the result does not
// depend on the thread count), folds the dense edge gradient onto the free
// weights through the model's tie map and adds the L2 term of
// training_objective.hpp.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/factor_graph.hpp"
#include "pgm/inference.hpp"
#include "pgm/training_objective.hpp"

namespace pgm::detail {

/// The objectives behind make_objective() other than the pseudo-likelihood.
std::unique_ptr<TrainingObjective> make_likelihood(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                   const ObjectiveOptions& options);
std::unique_ptr<TrainingObjective> make_bethe_likelihood(const CrfModel& model,
                                                         std::span<const LabelledCrfGraph> graphs,
                                                         const ObjectiveOptions& options);
std::unique_ptr<TrainingObjective> make_trw_likelihood(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                       const ObjectiveOptions& options);
std::unique_ptr<TrainingObjective> make_max_margin(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                   const ObjectiveOptions& options);

/// Log-potentials of one graph at the current weights: the unary scores of
/// node i (local index) at unary[unary_offset(i) ...], the table of edge k at
/// pairwise[pairwise_offset(k) ...] in the factor-graph order (a + K1 * b).
struct GraphScores {
  std::vector<double> unary;
  std::vector<double> pairwise;
};

class GraphObjective : public TrainingObjective {
 public:
  int num_parameters() const final { return num_parameters_; }
  int num_graphs() const final { return static_cast<int>(graph_node_.size()) - 1; }
  double evaluate(std::span<const double> w, std::span<double> gradient = {}) const final;

 protected:
  /// Packs `graphs` (validated; errors name the graph and `name`). Class
  /// weights are checked against the model and stored per node.
  GraphObjective(const CrfModel& model, std::span<const LabelledCrfGraph> graphs, const ObjectiveOptions& options,
                 std::string name);

  /// loss_g of graph `g` at the log-potentials `scores`; when `gradient` is
  /// non-empty, adds d loss_g / d(node weights, dense edge tables) into it
  /// (gradient_layout()). Called concurrently for different graphs.
  virtual double graph_loss(int g, const GraphScores& scores, std::span<double> gradient) const = 0;

  const std::string& name() const { return name_; }
  const ObjectiveOptions& options() const { return options_; }

  int num_nodes(int g) const {
    return graph_node_[static_cast<std::size_t>(g) + 1] - graph_node_[static_cast<std::size_t>(g)];
  }
  int num_edges(int g) const {
    return graph_edge_[static_cast<std::size_t>(g) + 1] - graph_edge_[static_cast<std::size_t>(g)];
  }
  /// True label, class count and class weight of node i of graph g.
  int label(int g, int i) const { return node(g, i).label; }
  int num_classes(int g, int i) const { return node(g, i).num_classes; }
  double class_weight(int g, int i) const { return node(g, i).class_weight; }
  /// Local endpoints of edge k of graph g.
  int edge_first(int g, int k) const { return edge(g, k).first; }
  int edge_second(int g, int k) const { return edge(g, k).second; }
  std::int64_t unary_offset(int g, int i) const;
  std::int64_t pairwise_offset(int g, int k) const;

  /// The graph as a factor graph, in instantiate()'s variable and factor order
  /// (node i is variable i and factor i; edge k is factor num_nodes + k).
  /// `unary_bonus`, when non-empty, is added to the unary log-potentials
  /// (same layout as scores.unary).
  FactorGraph factor_graph(int g, const GraphScores& scores, std::span<const double> unary_bonus = {}) const;
  /// The graph's structure at zero weights (for checks done once).
  FactorGraph structure_graph(int g) const;
  /// Log-score of `labels` (one per node).
  double score(int g, const GraphScores& scores, std::span<const int> labels) const;
  /// score() at the true labels.
  double truth_score(int g, const GraphScores& scores) const;
  /// Adds the features of the assignment `labels` minus those of the truth.
  void add_features_minus_truth(int g, std::span<const int> labels, std::span<double> gradient) const;
  /// Adds the expected features under `marginals` (variable beliefs and factor
  /// beliefs in factor_graph()'s order) minus the features of the truth.
  void add_expected_minus_truth(int g, const MarginalResult& marginals, std::span<double> gradient) const;
  /// The same with the beliefs in the layouts of GraphScores: node i's at
  /// node_beliefs[unary_offset(g, i) ...], edge k's table at
  /// edge_beliefs[pairwise_offset(g, k) ...].
  void add_expected_minus_truth(int g, std::span<const double> node_beliefs, std::span<const double> edge_beliefs,
                                std::span<double> gradient) const;
  /// "training graph 3 (group 'kitchen')".
  std::string graph_name(int g) const;

 private:
  struct NodeRecord {
    int type;
    int label;
    int num_classes;
    int num_features;
    double class_weight;
    std::int64_t feature_offset;     // into features_
    std::int64_t confidence_offset;  // into confidence_, -1 when the confidence does not enter
    std::int64_t unary_offset;       // into GraphScores::unary, local to the graph
  };
  struct EdgeRecord {
    int type;
    int first;  // local node index
    int second;
    int num_features;
    std::int64_t feature_offset;
    std::int64_t pairwise_offset;  // into GraphScores::pairwise, local to the graph
  };

  const NodeRecord& node(int g, int i) const {
    return nodes_[static_cast<std::size_t>(graph_node_[static_cast<std::size_t>(g)] + i)];
  }
  const EdgeRecord& edge(int g, int k) const {
    return edges_[static_cast<std::size_t>(graph_edge_[static_cast<std::size_t>(g)] + k)];
  }
  void compute_scores(int g, std::span<const double> w, const std::vector<std::vector<double>>& dense,
                      GraphScores& scores) const;
  void evaluate_block(int block, std::span<const double> w, const std::vector<std::vector<double>>& dense,
                      std::span<double> out, bool with_gradient, GraphScores& scores) const;

  std::string name_;
  ObjectiveOptions options_;
  int num_parameters_ = 0;
  int num_node_parameters_ = 0;
  std::vector<UnaryMode> unary_mode_;         // per node type
  std::vector<int> node_offset_;              // per node type
  std::vector<std::vector<int>> edge_index_;  // per edge type, the model's dense -> free map
  std::vector<std::int64_t> dense_offset_;    // per edge type, into a gradient buffer
  std::size_t gradient_size_ = 0;             // node weights + dense tables
  std::vector<NodeRecord> nodes_;
  std::vector<EdgeRecord> edges_;
  std::vector<double> features_;
  std::vector<double> confidence_;
  std::vector<int> graph_node_;  // G + 1 offsets
  std::vector<int> graph_edge_;
  std::vector<std::int64_t> graph_unary_size_;
  std::vector<std::int64_t> graph_pairwise_size_;
  std::vector<std::string> groups_;
};

}  // namespace pgm::detail
