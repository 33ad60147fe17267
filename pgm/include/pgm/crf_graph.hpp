#pragma once
// A scene graph instance of a CRF model: the objects (nodes) with their raw
// features and optional confidence vectors, and the relations (edges) with
// their raw features. A plain value type; `instantiate` turns it into a factor
// graph for any inference method of the library.

#include <vector>

#include "pgm/crf_model.hpp"
#include "pgm/factor_graph.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm {

struct CrfNode {
  /// Index into CrfModel::node_types().
  int type = 0;
  /// Raw (not standardised) feature values, one per NodeType::features entry,
  /// in that order; without the bias, which the model adds.
  std::vector<double> features;
  /// Confidence of a local recogniser per class of the node type
  /// (NodeType::classes order), each in [0, 1] by convention (any finite
  /// non-negative value is accepted). Empty: no local recogniser result; the
  /// unary is then w_l . f in every unary mode.
  std::vector<double> confidence;
};

struct CrfEdge {
  /// Endpoints (indices into CrfGraph::nodes), kept in this order: the
  /// first one has node type EdgeType::first, and asymmetric features (a
  /// signed angle, a difference) are measured from `first` to `second`.
  int first = 0;
  int second = 0;
  /// Index into CrfModel::edge_types().
  int type = 0;
  /// Raw feature values, one per EdgeType::features entry, without the bias.
  std::vector<double> features;
};

struct CrfGraph {
  std::vector<CrfNode> nodes;
  std::vector<CrfEdge> edges;
};

/// Throws ModelError (naming the node or edge and what is wrong) unless every
/// node and edge has a type of `model`, the right number of finite features,
/// an empty or full-length finite non-negative confidence vector, endpoints in
/// range, distinct and of the edge type's node types.
void validate(const CrfModel& model, const CrfGraph& graph);

/// The factor graph of `graph` under `model`: variable i is node i (with the
/// node type's number of classes), one unary factor per node (factor i), then
/// one pairwise factor per edge on (first, second) in edge order. Validates.
FactorGraph instantiate(const CrfModel& model, const CrfGraph& graph);

/// The same model as the pairwise fast path, built directly (no FactorGraph
/// on the way): the same numbers as PairwiseModel::from(instantiate(...)).
PairwiseModel instantiate_pairwise(const CrfModel& model, const CrfGraph& graph);

/// Instantiates graph after graph of one model into the pairwise form,
/// reusing the target's storage: the dense edge weights are expanded once,
/// and a graph no larger than an earlier one is built without allocating.
/// For callers that solve a new instance of the same model often (a frame
/// pipeline). The model must outlive the instantiator and keep its
/// parameters (call refresh() after changing them).
class PairwiseInstantiator {
 public:
  explicit PairwiseInstantiator(const CrfModel& model);
  /// Re-reads the model's parameters.
  void refresh();
  /// Validates `graph` (ModelError as validate()) and builds it into `out`:
  /// variable i is node i, the unary of the node's features and confidence,
  /// then one edge per CrfEdge (first, second) in order.
  void instantiate(const CrfGraph& graph, PairwiseModel& out);

 private:
  const CrfModel* model_;
  std::vector<std::vector<double>> weights_;  // per edge type: each effective feature's K1 * K2 weights
  std::vector<int> cardinalities_;
  std::vector<double> x_;
};

}  // namespace pgm
