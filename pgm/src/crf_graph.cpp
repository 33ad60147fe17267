#include "pgm/crf_graph.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <string>

namespace pgm {

namespace {

bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// The dense edge weights of every edge type, transposed so that feature f's
// K1 x K2 weights are contiguous: entry (f, k) at f * K1 * K2 + k.
std::vector<std::vector<double>> feature_major_weights(const CrfModel& model) {
  std::vector<std::vector<double>> out(static_cast<std::size_t>(model.num_edge_types()));
  std::vector<double> dense;
  for (int e = 0; e < model.num_edge_types(); ++e) {
    dense.resize(model.edge_parameter_index(e).size());
    model.expand_edge_weights(e, model.parameters(), dense);
    const auto nf = static_cast<std::size_t>(model.edge_type(e).num_effective_features());
    const std::size_t kk = nf == 0 ? 0 : dense.size() / nf;
    auto& t = out[static_cast<std::size_t>(e)];
    t.resize(dense.size());
    for (std::size_t k = 0; k < kk; ++k) {
      for (std::size_t f = 0; f < nf; ++f) t[f * kk + k] = dense[k * nf + f];
    }
  }
  return out;
}

// An edge's table: entry k is the sum over f of weight (f, k) times x[f],
// added in increasing f. Blocks of entries are summed over every feature in
// registers (the blocks vectorise), so the table is written once instead of
// once per feature; each entry's sum is the same, term by term.
void edge_table(const std::vector<double>& weights, std::span<const double> x, std::span<double> table) {
  constexpr std::size_t kBlock = 8;
  const std::size_t kk = table.size();
  const std::size_t nf = x.size();
  const double* w0 = weights.data();
  std::size_t k = 0;
  for (; k + kBlock <= kk; k += kBlock) {
    double acc[kBlock] = {};
    for (std::size_t f = 0; f < nf; ++f) {
      const double xf = x[f];
      const double* w = w0 + f * kk + k;
      for (std::size_t j = 0; j < kBlock; ++j) acc[j] += w[j] * xf;
    }
    for (std::size_t j = 0; j < kBlock; ++j) table[k + j] = acc[j];
  }
  for (; k < kk; ++k) {
    double acc = 0.0;
    for (std::size_t f = 0; f < nf; ++f) acc += w0[f * kk + k] * x[f];
    table[k] = acc;
  }
}

}  // namespace

void validate(const CrfModel& model, const CrfGraph& graph) {
  const int n = static_cast<int>(graph.nodes.size());
  for (int i = 0; i < n; ++i) {
    const CrfNode& node = graph.nodes[static_cast<std::size_t>(i)];
    // The message's prefix, built only for an error: a frame validates
    // every node and edge.
    const auto where = [i] { return "node " + std::to_string(i); };
    if (node.type < 0 || node.type >= model.num_node_types())
      throw ModelError(where() + ": node type " + std::to_string(node.type) + " out of range (the model has " +
                       std::to_string(model.num_node_types()) + ")");
    const NodeType& nt = model.node_type(node.type);
    if (node.features.size() != nt.features.size())
      throw ModelError(where() + ": " + std::to_string(node.features.size()) + " features, node type '" + nt.name +
                       "' expects " + std::to_string(nt.features.size()));
    if (!all_finite(node.features)) throw ModelError(where() + ": a feature is not finite");
    if (!node.confidence.empty()) {
      if (static_cast<int>(node.confidence.size()) != nt.num_classes())
        throw ModelError(where() + ": " + std::to_string(node.confidence.size()) + " confidences, node type '" +
                         nt.name + "' has " + std::to_string(nt.num_classes()) + " classes");
      for (double c : node.confidence)
        if (!std::isfinite(c) || c < 0.0) throw ModelError(where() + ": confidences must be finite and non-negative");
    }
  }
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    const CrfEdge& edge = graph.edges[k];
    const auto where = [k] { return "edge " + std::to_string(k); };
    if (edge.type < 0 || edge.type >= model.num_edge_types())
      throw ModelError(where() + ": edge type " + std::to_string(edge.type) + " out of range (the model has " +
                       std::to_string(model.num_edge_types()) + ")");
    const EdgeType& et = model.edge_type(edge.type);
    if (edge.first < 0 || edge.first >= n || edge.second < 0 || edge.second >= n)
      throw ModelError(where() + ": endpoint out of range (the graph has " + std::to_string(n) + " nodes)");
    if (edge.first == edge.second)
      throw ModelError(where() + ": both endpoints are node " + std::to_string(edge.first));
    if (graph.nodes[static_cast<std::size_t>(edge.first)].type != et.first ||
        graph.nodes[static_cast<std::size_t>(edge.second)].type != et.second)
      throw ModelError(where() + ": endpoint node types do not match edge type '" + et.name + "'");
    if (edge.features.size() != et.features.size())
      throw ModelError(where() + ": " + std::to_string(edge.features.size()) + " features, edge type '" + et.name +
                       "' expects " + std::to_string(et.features.size()));
    if (!all_finite(edge.features)) throw ModelError(where() + ": a feature is not finite");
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
    model.node_features(node.type, node.features, node.confidence, x);
    Eigen::ArrayXd u(nt.num_classes());
    model.unary_scores(node.type, x, node.confidence, std::span<double>(u.data(), static_cast<std::size_t>(u.size())));
    fg.add_unary(static_cast<VarIndex>(i), std::move(u));
  }
  const std::vector<std::vector<double>> weights = feature_major_weights(model);
  for (const CrfEdge& edge : graph.edges) {
    const EdgeType& et = model.edge_type(edge.type);
    const int k1 = model.node_type(et.first).num_classes();
    const int k2 = model.node_type(et.second).num_classes();
    const int nf = et.num_effective_features();
    x.resize(static_cast<std::size_t>(nf));
    model.edge_features(edge.type, edge.features, x);
    Eigen::ArrayXd table(static_cast<Eigen::Index>(k1) * k2);
    edge_table(weights[static_cast<std::size_t>(edge.type)], x,
               std::span<double>(table.data(), static_cast<std::size_t>(table.size())));
    fg.add_factor({edge.first, edge.second}, std::move(table));
  }
  return fg;
}

PairwiseModel instantiate_pairwise(const CrfModel& model, const CrfGraph& graph) {
  PairwiseModel out;
  PairwiseInstantiator(model).instantiate(graph, out);
  return out;
}

PairwiseInstantiator::PairwiseInstantiator(const CrfModel& model) : model_(&model) { refresh(); }

void PairwiseInstantiator::refresh() { weights_ = feature_major_weights(*model_); }

void PairwiseInstantiator::instantiate(const CrfGraph& graph, PairwiseModel& out) {
  const CrfModel& model = *model_;
  validate(model, graph);
  cardinalities_.resize(graph.nodes.size());
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    cardinalities_[i] = model.node_type(graph.nodes[i].type).num_classes();
  }
  out.reset(cardinalities_);
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    const CrfNode& node = graph.nodes[i];
    const NodeType& nt = model.node_type(node.type);
    x_.resize(static_cast<std::size_t>(nt.num_effective_features()));
    model.node_features(node.type, node.features, node.confidence, x_);
    model.unary_scores(node.type, x_, node.confidence, out.mutable_unary(static_cast<VarIndex>(i)));
  }
  for (const CrfEdge& edge : graph.edges) {
    const EdgeType& et = model.edge_type(edge.type);
    const int nf = et.num_effective_features();
    x_.resize(static_cast<std::size_t>(nf));
    model.edge_features(edge.type, edge.features, x_);
    edge_table(weights_[static_cast<std::size_t>(edge.type)], x_, out.add_edge(edge.first, edge.second));
  }
  out.finalize();
}

}  // namespace pgm
