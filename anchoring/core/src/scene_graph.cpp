#include "anchoring/scene_graph.hpp"

#include <cmath>
#include <stdexcept>

#include "pgm/errors.hpp"

namespace anchoring {

void SceneGraphOptions::validate() const {
  if (!(context_range >= 0.0) || !std::isfinite(context_range)) {
    throw pgm::OptionsError("SceneGraphOptions.context_range must be finite and >= 0 (metres)");
  }
}

void SceneGraphBuilder::build(std::span<const Eigen::Vector3d> positions, std::span<const char> tracked,
                              const SceneGraphOptions& options, SceneGraph& out) {
  options.validate();
  if (positions.size() != tracked.size()) {
    throw std::invalid_argument("scene graph: " + std::to_string(positions.size()) + " positions but " +
                                std::to_string(tracked.size()) + " states");
  }
  const std::size_t n = positions.size();
  const double range = options.context_range;
  out.anchor_of_node.clear();
  in_graph_.assign(n, 0);
  for (std::size_t a = 0; a < n; ++a) {
    if (tracked[a]) {
      in_graph_[a] = 1;
      out.anchor_of_node.push_back(static_cast<int>(a));
    }
  }
  // Breadth-first growth: every node that joins may pull in further
  // untracked anchors within range of it, in index order.
  if (out.anchor_of_node.size() < n) {
    anchors_grid_.build(positions, range);
    for (std::size_t head = 0; head < out.anchor_of_node.size(); ++head) {
      anchors_grid_.within(positions[static_cast<std::size_t>(out.anchor_of_node[head])], range, near_);
      for (int a : near_) {
        if (in_graph_[static_cast<std::size_t>(a)]) continue;
        in_graph_[static_cast<std::size_t>(a)] = 1;
        out.anchor_of_node.push_back(a);
      }
    }
  }
  node_positions_.resize(out.anchor_of_node.size());
  for (std::size_t i = 0; i < out.anchor_of_node.size(); ++i) {
    node_positions_[i] = positions[static_cast<std::size_t>(out.anchor_of_node[i])];
  }
  pairs_within(node_positions_, range, nodes_grid_, out.edges);
}

SceneGraph build_scene_graph(const std::vector<Eigen::Vector3d>& positions, const std::vector<bool>& tracked,
                             const SceneGraphOptions& options) {
  const std::vector<char> states(tracked.begin(), tracked.end());
  SceneGraphBuilder builder;
  SceneGraph sg;
  builder.build(positions, states, options, sg);
  return sg;
}

}  // namespace anchoring
