#include "anchoring/scene_graph.hpp"

#include <cmath>
#include <stdexcept>

#include "pgm/inference.hpp"

namespace anchoring {

void SceneGraphOptions::validate() const {
  if (!(context_range >= 0.0) || !std::isfinite(context_range)) {
    throw pgm::OptionsError("SceneGraphOptions.context_range must be finite and >= 0 (metres)");
  }
}

SceneGraph build_scene_graph(const std::vector<Eigen::Vector3d>& positions,
                             const std::vector<bool>& tracked, const SceneGraphOptions& options) {
  options.validate();
  if (positions.size() != tracked.size()) {
    throw std::invalid_argument("scene graph: " + std::to_string(positions.size()) +
                                " positions but " + std::to_string(tracked.size()) + " states");
  }
  const double r2 = options.context_range * options.context_range;
  auto within = [r2](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return (a.head<2>() - b.head<2>()).squaredNorm() <= r2;
  };
  const std::size_t n = positions.size();
  SceneGraph sg;
  std::vector<char> in_graph(n, 0);
  for (std::size_t a = 0; a < n; ++a) {
    if (tracked[a]) {
      in_graph[a] = 1;
      sg.anchor_of_node.push_back(static_cast<int>(a));
    }
  }
  // Breadth-first growth: every node that joins may pull in further
  // untracked anchors within range of it.
  for (std::size_t head = 0; head < sg.anchor_of_node.size(); ++head) {
    const Eigen::Vector3d& p = positions[static_cast<std::size_t>(sg.anchor_of_node[head])];
    for (std::size_t a = 0; a < n; ++a) {
      if (in_graph[a]) continue;
      if (within(positions[a], p)) {
        in_graph[a] = 1;
        sg.anchor_of_node.push_back(static_cast<int>(a));
      }
    }
  }
  const int nodes = sg.num_nodes();
  sg.graph = SceneGraphStructure(static_cast<std::size_t>(nodes));
  for (int i = 0; i < nodes; ++i) sg.graph[static_cast<std::size_t>(i)].anchor = sg.anchor_of_node[static_cast<std::size_t>(i)];
  for (int i = 0; i < nodes; ++i) {
    const Eigen::Vector3d& pi = positions[static_cast<std::size_t>(sg.anchor_of_node[static_cast<std::size_t>(i)])];
    for (int j = i + 1; j < nodes; ++j) {
      const Eigen::Vector3d& pj = positions[static_cast<std::size_t>(sg.anchor_of_node[static_cast<std::size_t>(j)])];
      if (within(pi, pj)) {
        sg.edges.emplace_back(i, j);
        boost::add_edge(static_cast<std::size_t>(i), static_cast<std::size_t>(j), sg.graph);
      }
    }
  }
  return sg;
}

}  // namespace anchoring
