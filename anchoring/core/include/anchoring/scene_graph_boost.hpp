#pragma once
// The scene graph as a Boost.Graph, for Boost's graph algorithms (connected
// components, searches). The frame pipeline does not build it; include this
// header only where a Boost.Graph algorithm is wanted.

#include <cstddef>

#include <boost/graph/adjacency_list.hpp>

#include "anchoring/scene_graph.hpp"

namespace anchoring {

/// Node property of the Boost.Graph form: the anchor a node stands for.
struct SceneNode {
  int anchor = -1;
};
using SceneGraphStructure = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, SceneNode>;

/// The scene graph as a Boost.Graph: node i is node i, its anchor the node
/// property, one undirected edge per scene-graph edge.
inline SceneGraphStructure to_boost_graph(const SceneGraph& graph) {
  SceneGraphStructure g(static_cast<std::size_t>(graph.num_nodes()));
  for (int i = 0; i < graph.num_nodes(); ++i) {
    g[static_cast<std::size_t>(i)].anchor = graph.anchor_of_node[static_cast<std::size_t>(i)];
  }
  for (const auto& [u, v] : graph.edges) boost::add_edge(static_cast<std::size_t>(u), static_cast<std::size_t>(v), g);
  return g;
}

}  // namespace anchoring
