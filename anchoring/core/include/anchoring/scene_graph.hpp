#pragma once
// The scene graph of joint object recognition (Section 4.3.2): a node for
// every tracked anchor, then, recursively, a node for every untracked anchor
// closer than the context range to a node already in the graph (objects out
// of view but near observed ones); an edge between every pair of nodes within
// the context range of each other (horizontal centroid distance).

#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "anchoring/planar_grid.hpp"

namespace anchoring {

struct SceneGraphOptions {
  /// Context range (metres, horizontal distance between box centroids, the
  /// Table 3 hdist_centroids) deciding both which untracked anchors join and
  /// which nodes are linked; two anchors are within range when their distance
  /// is <= context_range (the same rule as anchoring/scene_features.hpp). The
  /// paper gives no value; 0.6 m links an object to the neighbours of its
  /// place setting and the shared items in the middle of the table without
  /// linking the far side of a large table.
  double context_range = 0.6;
  /// Throws pgm::OptionsError naming the bad field.
  void validate() const;
};

/// The scene graph: its nodes (anchors) and its context edges.
struct SceneGraph {
  /// Node index -> anchor index; tracked anchors first (in input order), then
  /// untracked anchors in the order they joined.
  std::vector<int> anchor_of_node;
  /// Edges as node pairs (first < second), sorted.
  std::vector<std::pair<int, int>> edges;

  int num_nodes() const { return static_cast<int>(anchor_of_node.size()); }
  int num_edges() const { return static_cast<int>(edges.size()); }
};

/// Builds scene graphs frame after frame, reusing its storage and that of
/// the graph it fills: a graph of the same size is rebuilt without
/// allocating. The nodes and edges come from a planar grid, in time linear in
/// the anchors plus the edges; the result is the same as testing every pair
/// (tested against that).
class SceneGraphBuilder {
 public:
  /// `tracked[a]` != 0 for a tracked anchor; std::invalid_argument when the
  /// lengths differ.
  void build(std::span<const Eigen::Vector3d> positions, std::span<const char> tracked,
             const SceneGraphOptions& options, SceneGraph& out);

 private:
  PlanarGrid anchors_grid_;
  PlanarGrid nodes_grid_;
  std::vector<char> in_graph_;
  std::vector<int> near_;
  std::vector<Eigen::Vector3d> node_positions_;
};

/// Builds the scene graph over anchors with centroids `positions` and states
/// `tracked` (same length; std::invalid_argument otherwise).
SceneGraph build_scene_graph(const std::vector<Eigen::Vector3d>& positions, const std::vector<bool>& tracked,
                             const SceneGraphOptions& options = {});

// The Boost.Graph form of a scene graph is in anchoring/scene_graph_boost.hpp,
// so that this header does not bring Boost.Graph to every user of the core.

}  // namespace anchoring
