#include "pgm/crf_graph.hpp"

#include <cmath>
#include <string>

namespace pgm {

namespace {

bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

void validate(const CrfModel& model, const CrfGraph& graph) {
  const int n = static_cast<int>(graph.nodes.size());
  for (int i = 0; i < n; ++i) {
    const CrfNode& node = graph.nodes[static_cast<std::size_t>(i)];
    const std::string where = "node " + std::to_string(i);
    if (node.type < 0 || node.type >= model.num_node_types())
      throw ModelError(where + ": node type " + std::to_string(node.type) + " out of range (the model has " +
                       std::to_string(model.num_node_types()) + ")");
    const NodeType& nt = model.node_type(node.type);
    if (node.features.size() != nt.features.size())
      throw ModelError(where + ": " + std::to_string(node.features.size()) + " features, node type '" +
                       nt.name + "' expects " + std::to_string(nt.features.size()));
    if (!all_finite(node.features)) throw ModelError(where + ": a feature is not finite");
    if (!node.confidence.empty()) {
      if (static_cast<int>(node.confidence.size()) != nt.num_classes())
        throw ModelError(where + ": " + std::to_string(node.confidence.size()) +
                         " confidences, node type '" + nt.name + "' has " +
                         std::to_string(nt.num_classes()) + " classes");
      for (double c : node.confidence)
        if (!std::isfinite(c) || c < 0.0)
          throw ModelError(where + ": confidences must be finite and non-negative");
    }
  }
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    const CrfEdge& edge = graph.edges[k];
    const std::string where = "edge " + std::to_string(k);
    if (edge.type < 0 || edge.type >= model.num_edge_types())
      throw ModelError(where + ": edge type " + std::to_string(edge.type) + " out of range (the model has " +
                       std::to_string(model.num_edge_types()) + ")");
    const EdgeType& et = model.edge_type(edge.type);
    if (edge.first < 0 || edge.first >= n || edge.second < 0 || edge.second >= n)
      throw ModelError(where + ": endpoint out of range (the graph has " + std::to_string(n) + " nodes)");
    if (edge.first == edge.second) throw ModelError(where + ": both endpoints are node " + std::to_string(edge.first));
    if (graph.nodes[static_cast<std::size_t>(edge.first)].type != et.first ||
        graph.nodes[static_cast<std::size_t>(edge.second)].type != et.second)
      throw ModelError(where + ": endpoint node types do not match edge type '" + et.name + "'");
    if (edge.features.size() != et.features.size())
      throw ModelError(where + ": " + std::to_string(edge.features.size()) + " features, edge type '" + et.name +
                       "' expects " + std::to_string(et.features.size()));
    if (!all_finite(edge.features)) throw ModelError(where + ": a feature is not finite");
  }
}

FactorGraph instantiate(const CrfModel& model, const CrfGraph& graph) {
  validate(model, graph);
  FactorGraph fg;
  for (const CrfNode& node : graph.nodes) fg.add_variable(model.node_type(node.type).num_classes());
  std::vector<double> x;
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    const CrfNode& node = graph.nodes[i];
    const NodeType& nt = model.node_type(node.type);
    x.resize(static_cast<std::size_t>(nt.num_effective_features()));
    model.node_features(node.type, node.features, x);
    Eigen::ArrayXd u(nt.num_classes());
    model.unary_scores(node.type, x, node.confidence, std::span<double>(u.data(), static_cast<std::size_t>(u.size())));
    fg.add_unary(static_cast<VarIndex>(i), std::move(u));
  }
  std::vector<std::vector<double>> dense(static_cast<std::size_t>(model.num_edge_types()));
  for (int e = 0; e < model.num_edge_types(); ++e) {
    dense[static_cast<std::size_t>(e)].resize(model.edge_parameter_index(e).size());
    model.expand_edge_weights(e, model.parameters(), dense[static_cast<std::size_t>(e)]);
  }
  for (const CrfEdge& edge : graph.edges) {
    const EdgeType& et = model.edge_type(edge.type);
    const int k1 = model.node_type(et.first).num_classes();
    const int k2 = model.node_type(et.second).num_classes();
    const int nf = et.num_effective_features();
    x.resize(static_cast<std::size_t>(nf));
    model.edge_features(edge.type, edge.features, x);
    const std::vector<double>& d = dense[static_cast<std::size_t>(edge.type)];
    Eigen::ArrayXd table(static_cast<Eigen::Index>(k1) * k2);
    for (Eigen::Index k = 0; k < table.size(); ++k) {
      double s = 0.0;
      const double* row = d.data() + k * nf;
      for (int f = 0; f < nf; ++f) s += row[f] * x[static_cast<std::size_t>(f)];
      table[k] = s;
    }
    fg.add_factor({edge.first, edge.second}, std::move(table));
  }
  return fg;
}

PairwiseModel instantiate_pairwise(const CrfModel& model, const CrfGraph& graph) {
  return PairwiseModel::from(instantiate(model, graph));
}

}  // namespace pgm
