#include "anchoring/scene_features.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "anchoring/planar_grid.hpp"
#include "features/pairwise_features.hpp"
#include "features/unary_features.hpp"

namespace anchoring {

void SceneFeatureOptions::validate() const {
  if (!std::isfinite(context_range) || context_range < 0.0) {
    throw std::invalid_argument("SceneFeatureOptions.context_range: must be a finite distance >= 0 metres, got " +
                                std::to_string(context_range));
  }
}

pgm::CrfSchema scene_schema(std::vector<std::string> classes) {
  pgm::CrfSchema schema;
  pgm::NodeType node;
  node.name = kObjectNodeType;
  node.classes = std::move(classes);
  for (auto n : features::kUnaryFeatureNames) node.features.emplace_back(n);
  schema.node_types.push_back(std::move(node));
  pgm::EdgeType edge;
  edge.name = kObjectEdgeType;
  edge.first = 0;
  edge.second = 0;
  for (int f = 1; f < features::kPairwiseFeatureCount; ++f) {
    edge.features.emplace_back(features::kPairwiseFeatureNames[static_cast<std::size_t>(f)]);
  }
  schema.edge_types.push_back(std::move(edge));
  return schema;
}

void build_scene_graph(const features::Table& table, std::span<const features::OrientedBox> boxes,
                       std::span<const Eigen::VectorXd> confidences, std::span<const std::pair<int, int>> edges,
                       pgm::CrfGraph& out) {
  if (!confidences.empty() && confidences.size() != boxes.size()) {
    throw std::invalid_argument("build_scene_graph: " + std::to_string(confidences.size()) +
                                " confidence vectors for " + std::to_string(boxes.size()) + " boxes");
  }
  constexpr auto kU = static_cast<std::size_t>(features::kUnaryFeatureCount);
  constexpr auto kP = static_cast<std::size_t>(features::kPairwiseFeatureCount - 1);  // no bias column
  const std::size_t n = boxes.size();
  out.nodes.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    pgm::CrfNode& node = out.nodes[i];
    node.type = 0;
    node.features.resize(kU);
    Eigen::Map<features::UnaryFeatureVector>(node.features.data()) = features::unary_features(boxes[i], table);
    if (confidences.empty()) {
      node.confidence.clear();
    } else {
      const Eigen::VectorXd& c = confidences[i];
      node.confidence.assign(c.data(), c.data() + c.size());
    }
  }
  out.edges.resize(edges.size());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto [i, j] = edges[e];
    if (i < 0 || j <= i || static_cast<std::size_t>(j) >= n) {
      throw std::invalid_argument("build_scene_graph: edge " + std::to_string(e) + " (" + std::to_string(i) + ", " +
                                  std::to_string(j) + ") is not a pair i < j of the " + std::to_string(n) + " boxes");
    }
    pgm::CrfEdge& edge = out.edges[e];
    edge.first = i;
    edge.second = j;
    edge.type = 0;
    const auto bi = static_cast<std::size_t>(i);
    const auto bj = static_cast<std::size_t>(j);
    const Eigen::Map<const features::UnaryFeatureVector> ui(out.nodes[bi].features.data());
    const Eigen::Map<const features::UnaryFeatureVector> uj(out.nodes[bj].features.data());
    const features::PairwiseFeatureVector f = features::pairwise_features(boxes[bi], ui, boxes[bj], uj, table);
    edge.features.resize(kP);
    std::copy(f.data() + 1, f.data() + 1 + kP, edge.features.begin());
  }
}

void build_scene_graph(const features::Table& table, std::span<const features::OrientedBox> boxes,
                       std::span<const Eigen::VectorXd> confidences, const SceneFeatureOptions& options,
                       pgm::CrfGraph& out) {
  options.validate();
  std::vector<Eigen::Vector3d> centres;
  centres.reserve(boxes.size());
  for (const auto& b : boxes) centres.push_back(b.center);
  PlanarGrid grid;
  std::vector<std::pair<int, int>> edges;
  pairs_within(centres, options.context_range, grid, edges);
  build_scene_graph(table, boxes, confidences, edges, out);
}

pgm::CrfGraph build_scene_graph(const features::Table& table, std::span<const features::OrientedBox> boxes,
                                const SceneFeatureOptions& options) {
  pgm::CrfGraph g;
  build_scene_graph(table, boxes, {}, options, g);
  return g;
}

pgm::CrfDataset kth_dataset(std::span<const features::KthScene> scenes, const SceneFeatureOptions& options) {
  options.validate();
  std::set<std::string> categories;
  for (const auto& s : scenes) {
    for (const auto& o : s.objects) categories.insert(o.category);
  }
  std::vector<std::string> classes(categories.begin(), categories.end());
  pgm::CrfDataset ds;
  ds.schema = scene_schema(classes);
  std::vector<features::OrientedBox> boxes;
  for (const auto& s : scenes) {
    boxes.clear();
    pgm::LabelledCrfGraph lg;
    lg.group = s.desk;
    for (const auto& o : s.objects) {
      boxes.push_back(o.box);
      const auto it = std::lower_bound(classes.begin(), classes.end(), o.category);
      lg.labels.push_back(static_cast<int>(it - classes.begin()));
    }
    build_scene_graph(s.table, boxes, {}, options, lg.graph);
    ds.graphs.push_back(std::move(lg));
  }
  return ds;
}

}  // namespace anchoring
