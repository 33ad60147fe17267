#include "anchoring/scene_features.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "features/pairwise_features.hpp"
#include "features/unary_features.hpp"
#include "pgm/crf_model.hpp"

namespace anchoring {
namespace {

features::Table l_table() {
  return features::Table::from_polygon({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 0.7);
}

features::OrientedBox box(double x, double y, double dx, double dy, double dz) {
  features::OrientedBox b;
  b.center = {x, y, 0.7 + dz / 2};
  b.size = {dx, dy, dz};
  return b;
}

std::vector<features::OrientedBox> three_boxes() {
  // Pairwise horizontal distances: 0-1 1.005, 0-2 0.224, 1-2 0.906.
  return {box(0.5, 0.4, 0.4, 0.3, 0.2), box(1.5, 0.5, 0.2, 0.2, 0.5), box(0.6, 0.6, 0.1, 0.1, 0.1)};
}

TEST(SceneFeatures, SchemaNamesTheTable2AndTable3Features) {
  const pgm::CrfSchema s = scene_schema({"a", "b"});
  ASSERT_EQ(s.node_types.size(), 1u);
  ASSERT_EQ(s.edge_types.size(), 1u);
  EXPECT_EQ(s.node_types[0].features.size(), 7u);
  EXPECT_EQ(s.node_types[0].features[5], "table_border_distance");
  EXPECT_EQ(s.edge_types[0].features, (std::vector<std::string>{"volume_ratio", "hdist_centroids", "table_border_diff",
                                                                "table_center_diff", "table_angle_diff"}));
  EXPECT_NO_THROW(pgm::CrfModel(s.node_types, s.edge_types));
}

TEST(SceneFeatures, EdgesJoinObjectsWithinTheContextRange) {
  const auto boxes = three_boxes();
  SceneFeatureOptions opt;
  opt.context_range = 0.6;
  pgm::CrfGraph g = build_scene_graph(l_table(), boxes, opt);
  ASSERT_EQ(g.nodes.size(), 3u);
  ASSERT_EQ(g.edges.size(), 1u);
  EXPECT_EQ(g.edges[0].first, 0);
  EXPECT_EQ(g.edges[0].second, 2);
  opt.context_range = 1.0;
  g = build_scene_graph(l_table(), boxes, opt);
  ASSERT_EQ(g.edges.size(), 2u);
  EXPECT_EQ(g.edges[1].first, 1);
  EXPECT_EQ(g.edges[1].second, 2);
  opt.context_range = 0.0;
  EXPECT_TRUE(build_scene_graph(l_table(), boxes, opt).edges.empty());
  opt.context_range = 5.0;
  EXPECT_EQ(build_scene_graph(l_table(), boxes, opt).edges.size(), 3u);
}

TEST(SceneFeatures, NodeAndEdgeFeaturesAreTheTable2AndTable3Values) {
  const auto boxes = three_boxes();
  const features::Table t = l_table();
  SceneFeatureOptions opt;
  opt.context_range = 1.0;
  const pgm::CrfGraph g = build_scene_graph(t, boxes, opt);
  // Node 0 by hand (see unary_features_test): 0.024, 0.12, 0.1, 4/3, 0.4, 0.4, ...
  EXPECT_NEAR(g.nodes[0].features[0], 0.024, 1e-12);
  EXPECT_NEAR(g.nodes[0].features[3], 4.0 / 3.0, 1e-12);
  EXPECT_NEAR(g.nodes[0].features[5], 0.4, 1e-12);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto u = features::unary_features(boxes[i], t);
    for (int f = 0; f < 7; ++f) EXPECT_EQ(g.nodes[i].features[static_cast<std::size_t>(f)], u[f]);
    EXPECT_TRUE(g.nodes[i].confidence.empty());
  }
  for (const auto& e : g.edges) {
    const auto p = features::pairwise_features(boxes[static_cast<std::size_t>(e.first)],
                                               boxes[static_cast<std::size_t>(e.second)], t);
    ASSERT_EQ(e.features.size(), 5u);
    for (int f = 0; f < 5; ++f) EXPECT_EQ(e.features[static_cast<std::size_t>(f)], p[f + 1]);
  }
  // Edge (0, 2): hdist sqrt(0.01 + 0.04).
  EXPECT_NEAR(g.edges[0].features[1], std::sqrt(0.05), 1e-12);
}

TEST(SceneFeatures, RigidMotionOfTheSceneLeavesTheGraphUnchanged) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> shift(-3.0, 3.0);
  const auto boxes = three_boxes();
  const features::Table t = l_table();
  SceneFeatureOptions opt;
  opt.context_range = 1.0;
  const pgm::CrfGraph g0 = build_scene_graph(t, boxes, opt);
  for (int trial = 0; trial < 20; ++trial) {
    const double th = angle(rng);
    const Eigen::Vector2d tr(shift(rng), shift(rng));
    const Eigen::Matrix2d r = Eigen::Rotation2Dd(th).toRotationMatrix();
    std::vector<Eigen::Vector2d> poly;
    for (const auto& v : t.polygon) poly.push_back(r * v + tr);
    std::vector<features::OrientedBox> moved = boxes;
    for (auto& b : moved) {
      b.center.head<2>() = r * b.center.head<2>() + tr;
      b.yaw += th;
    }
    const pgm::CrfGraph g1 = build_scene_graph(features::Table::from_polygon(poly, t.height), moved, opt);
    ASSERT_EQ(g1.edges.size(), g0.edges.size());
    for (std::size_t i = 0; i < g0.nodes.size(); ++i)
      for (std::size_t f = 0; f < 7; ++f) EXPECT_NEAR(g1.nodes[i].features[f], g0.nodes[i].features[f], 1e-9);
    for (std::size_t e = 0; e < g0.edges.size(); ++e)
      for (std::size_t f = 0; f < 5; ++f) EXPECT_NEAR(g1.edges[e].features[f], g0.edges[e].features[f], 1e-9);
  }
}

TEST(SceneFeatures, RebuildingReusesTheGraphStorage) {
  const auto boxes = three_boxes();
  SceneFeatureOptions opt;
  opt.context_range = 1.0;
  pgm::CrfGraph g;
  build_scene_graph(l_table(), boxes, {}, opt, g);
  const double* node_data = g.nodes[1].features.data();
  const double* edge_data = g.edges[1].features.data();
  build_scene_graph(l_table(), boxes, {}, opt, g);
  EXPECT_EQ(g.nodes[1].features.data(), node_data);
  EXPECT_EQ(g.edges[1].features.data(), edge_data);
  // Fewer edges: the graph shrinks.
  opt.context_range = 0.6;
  build_scene_graph(l_table(), boxes, {}, opt, g);
  EXPECT_EQ(g.edges.size(), 1u);
}

TEST(SceneFeatures, ConfidencesAreCopiedAndTheirCountChecked) {
  const auto boxes = three_boxes();
  std::vector<Eigen::VectorXd> conf(3, Eigen::Vector2d(0.7, 0.3));
  pgm::CrfGraph g;
  build_scene_graph(l_table(), boxes, conf, SceneFeatureOptions{}, g);
  EXPECT_EQ(g.nodes[2].confidence, (std::vector<double>{0.7, 0.3}));
  conf.pop_back();
  EXPECT_THROW(build_scene_graph(l_table(), boxes, conf, SceneFeatureOptions{}, g), std::invalid_argument);
  SceneFeatureOptions bad;
  bad.context_range = -1.0;
  EXPECT_THROW(build_scene_graph(l_table(), boxes, {}, bad, g), std::invalid_argument);
}

TEST(SceneFeatures, KthFixtureBecomesALabelledDatasetGroupedByDesk) {
  const auto scenes = features::read_kth_directory(std::filesystem::path(CA_SOURCE_DIR) / "data/fixtures/kth");
  SceneFeatureOptions opt;
  opt.context_range = 0.5;
  const pgm::CrfDataset ds = kth_dataset(scenes, opt);
  const auto& classes = ds.schema.node_types[0].classes;
  EXPECT_EQ(classes, (std::vector<std::string>{"Keyboard", "Lamp", "Monitor", "Mouse", "Mug", "Pen"}));
  ASSERT_EQ(ds.graphs.size(), 3u);
  EXPECT_EQ(ds.graphs[0].group, "900-alice");
  EXPECT_EQ(ds.graphs[1].group, "900-alice");
  EXPECT_EQ(ds.graphs[2].group, "901");
  // Scene 2: Monitor, Monitor2, Keyboard, Pen, Pen2 -> instance suffixes merged.
  EXPECT_EQ(ds.graphs[1].labels, (std::vector<int>{2, 2, 0, 5, 5}));
  const pgm::CrfModel model(ds.schema.node_types, ds.schema.edge_types);
  for (const auto& g : ds.graphs) {
    EXPECT_NO_THROW(pgm::validate(model, g));
    for (const auto& e : g.graph.edges) EXPECT_LE(e.features[1], 0.5);
  }
  // The dataset survives the pgm file format.
  const pgm::CrfDataset back = pgm::parse_crf_dataset(pgm::format_crf_dataset(ds), "roundtrip");
  ASSERT_EQ(back.graphs.size(), 3u);
  EXPECT_EQ(back.graphs[1].labels, ds.graphs[1].labels);
  EXPECT_EQ(back.graphs[1].graph.edges.size(), ds.graphs[1].graph.edges.size());
  EXPECT_EQ(back.graphs[1].graph.nodes[3].features, ds.graphs[1].graph.nodes[3].features);
}

}  // namespace
}  // namespace anchoring
