#include "anchoring/scene_graph.hpp"
#include "anchoring/scene_graph_boost.hpp"

#include <algorithm>
#include <random>

#include <boost/graph/connected_components.hpp>
#include <gtest/gtest.h>

namespace anchoring {
namespace {

std::vector<int> sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(SceneGraph, OutOfViewAnchorJoinsThroughAChainOfNearbyAnchors) {
  // A tracked at x = 0; untracked B, C, D at 0.4 m steps; E far away.
  const std::vector<Eigen::Vector3d> p{{0, 0, 0}, {0.4, 0, 0}, {0.8, 0, 0}, {1.2, 0, 0}, {2.5, 0, 0}};
  const std::vector<bool> tracked{true, false, false, false, false};
  const SceneGraph g = build_scene_graph(p, tracked, {.context_range = 0.5});
  EXPECT_EQ(g.anchor_of_node, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(g.edges, (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 3}}));
  const SceneGraphStructure bg = to_boost_graph(g);
  EXPECT_EQ(boost::num_vertices(bg), 4u);
  EXPECT_EQ(boost::num_edges(bg), 3u);
  EXPECT_EQ(bg[3].anchor, 3);
}

TEST(SceneGraph, OutOfViewAnchorStaysOutWhenTheChainIsBroken) {
  // Same layout without B: C and D are more than the range away from A.
  const std::vector<Eigen::Vector3d> p{{0, 0, 0}, {0.8, 0, 0}, {1.2, 0, 0}};
  const std::vector<bool> tracked{true, false, false};
  const SceneGraph g = build_scene_graph(p, tracked, {.context_range = 0.5});
  EXPECT_EQ(g.anchor_of_node, (std::vector<int>{0}));
  EXPECT_TRUE(g.edges.empty());
}

TEST(SceneGraph, WithoutTrackedAnchorsTheGraphIsEmpty) {
  const std::vector<Eigen::Vector3d> p{{0, 0, 0}, {0.1, 0, 0}};
  const SceneGraph g = build_scene_graph(p, {false, false});
  EXPECT_EQ(g.num_nodes(), 0);
}

TEST(SceneGraph, TrackedAnchorsAreNodesEvenWhenIsolatedAndLinkWithinRange) {
  const std::vector<Eigen::Vector3d> p{{0, 0, 0}, {3, 0, 0}, {3.3, 0, 0}};
  const SceneGraph g = build_scene_graph(p, {true, true, true}, {.context_range = 0.5});
  EXPECT_EQ(g.anchor_of_node, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(g.edges, (std::vector<std::pair<int, int>>{{1, 2}}));
}

// The rule is equivalent to: the nodes are the anchors of every connected
// component (of the "within range" graph over all anchors) that holds a
// tracked anchor; the edges are all within-range pairs among them.
TEST(SceneGraph, NodesAreTheComponentsReachableFromTrackedAnchors) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coord(0.0, 2.0);
  std::bernoulli_distribution is_tracked(0.2);
  const double range = 0.35;
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 25;
    std::vector<Eigen::Vector3d> p;
    std::vector<bool> tracked;
    for (int i = 0; i < n; ++i) {
      p.emplace_back(coord(rng), coord(rng), coord(rng));  // height does not count
      tracked.push_back(is_tracked(rng));
    }
    SceneGraphStructure all(static_cast<std::size_t>(n));
    int expected_edges = 0;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if ((p[static_cast<std::size_t>(i)] - p[static_cast<std::size_t>(j)]).head<2>().norm() <= range)
          boost::add_edge(static_cast<std::size_t>(i), static_cast<std::size_t>(j), all);
    std::vector<int> component(static_cast<std::size_t>(n));
    boost::connected_components(all, component.data());
    std::vector<int> expected;
    for (int i = 0; i < n; ++i) {
      bool reached = false;
      for (int t = 0; t < n; ++t)
        reached = reached || (tracked[static_cast<std::size_t>(t)] &&
                              component[static_cast<std::size_t>(t)] == component[static_cast<std::size_t>(i)]);
      if (reached) expected.push_back(i);
    }
    for (int i : expected)
      for (int j : expected)
        if (i < j && (p[static_cast<std::size_t>(i)] - p[static_cast<std::size_t>(j)]).head<2>().norm() <= range)
          ++expected_edges;
    const SceneGraph g = build_scene_graph(p, tracked, {.context_range = range});
    EXPECT_EQ(sorted(g.anchor_of_node), expected);
    EXPECT_EQ(g.num_edges(), expected_edges);
    // Tracked anchors come first.
    for (int k = 0; k < g.num_nodes(); ++k) {
      if (k > 0 && tracked[static_cast<std::size_t>(g.anchor_of_node[static_cast<std::size_t>(k)])]) {
        EXPECT_TRUE(tracked[static_cast<std::size_t>(g.anchor_of_node[static_cast<std::size_t>(k - 1)])]);
      }
    }
  }
}

}  // namespace
}  // namespace anchoring
