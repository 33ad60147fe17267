#pragma once
// The pseudo-likelihood training objective of a CRF model over a labelled
// dataset (paper, Eq. 6 with the pseudo-likelihood in place of the
// likelihood), as a plain function object: value and analytic gradient with
// respect to the model's free weights. It knows nothing about optimisers.
//
//   J(w) = -(1/G) sum_g sum_i c(y_i) log P(y_i | y_N(i), x; w)
//          + (l2_node / 2) |w_node|^2 + (l2_edge / 2) |w_edge|^2
//
// G is the number of graphs, N(i) the neighbours of node i with their
// ground-truth labels, c(y_i) the class weight of node i's true class (1
// without class weights), w_node / w_edge the free weights of node / edge
// types. See docs/pgm/training.md for the gradient.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/inference.hpp"
#include "pgm/training_objective.hpp"

namespace pgm {

class PseudoLikelihood final : public TrainingObjective {
 public:
  /// Binds the objective to a model's structure (types, ties, standardisation
  /// and the current weights' layout) and to `graphs`, whose features are
  /// standardised and packed once here. `graphs` must use the model's type
  /// indices; throws ModelError when a graph is invalid for the model (message
  /// names the graph) or the dataset is empty, OptionsError on bad options.
  /// Keeps no reference to `model` or `graphs`.
  PseudoLikelihood(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                   PseudoLikelihoodOptions options = {});

  int num_parameters() const override { return num_parameters_; }
  int num_graphs() const override { return static_cast<int>(graph_node_.size()) - 1; }

  /// J(w); when `gradient` is non-empty (num_parameters() entries) it
  /// receives dJ/dw. `w` has num_parameters() entries.
  double evaluate(std::span<const double> w, std::span<double> gradient = {}) const override;

 private:
  struct NodeRecord {
    int type;
    int label;
    int num_classes;
    int num_features;
    double class_weight;
    std::int64_t feature_offset;     // into features_
    std::int64_t confidence_offset;  // into confidence_, -1 without confidence
    std::int64_t incidence_begin;    // into incidence_
    std::int64_t incidence_end;
  };
  struct EdgeRecord {
    int type;
    int first;  // global node index
    int second;
    int num_features;
    std::int64_t feature_offset;
  };
  struct Incidence {
    int edge;
    bool is_first;
  };

  void evaluate_block(int block, std::span<const double> w, const std::vector<std::vector<double>>& dense,
                      std::span<double> out, bool with_gradient, std::vector<double>& scratch) const;

  int num_parameters_ = 0;
  int num_node_parameters_ = 0;
  std::vector<UnaryMode> unary_mode_;         // per node type
  std::vector<double> confidence_floor_;      // per node type
  std::vector<int> node_offset_;              // per node type
  std::vector<std::vector<int>> edge_index_;  // per edge type, the model's dense -> free map
  std::vector<std::int64_t> dense_offset_;    // per edge type, into a block's gradient buffer
  std::size_t block_buffer_size_ = 0;
  int max_classes_ = 1;
  int max_nodes_ = 0;
  std::vector<NodeRecord> nodes_;
  std::vector<EdgeRecord> edges_;
  std::vector<Incidence> incidence_;
  std::vector<double> features_;
  std::vector<double> confidence_;
  std::vector<int> graph_node_;  // G + 1 offsets
  std::vector<int> graph_edge_;
  PseudoLikelihoodOptions options_;
};

}  // namespace pgm
