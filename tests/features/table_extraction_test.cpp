#include "features/table_extraction.hpp"

#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "features/polygon.hpp"

namespace features {
namespace {

struct FlatBox {  // axis-aligned object standing on the table (only its top is seen)
  double x0, y0, x1, y1, top;
};

struct SyntheticScene {
  std::vector<Eigen::Vector2d> table;
  double table_height = 0.75;
  std::vector<FlatBox> objects;
  double noise = 0.003;   // metres, along the viewing ray
  double dropout = 0.05;  // fraction of pixels without a measurement
};

// A camera 2.5 m above the floor looking straight down at (0.6, 0.5):
// optical x = map x, optical y = -map y, optical z = -map z.
Eigen::Isometry3d camera_to_map() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  t.linear() = r;
  t.translation() = Eigen::Vector3d(0.6, 0.5, 2.5);
  return t;
}

// Ray casting of floor (z = 0), table top and object tops, with noise along the ray.
OrganizedCloud render(const SyntheticScene& s, unsigned seed) {
  constexpr int kW = 200;
  constexpr int kH = 160;
  constexpr double kF = 150.0;
  OrganizedCloud cloud(kW, kH);
  const Eigen::Isometry3d pose = camera_to_map();
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, s.noise);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      if (unit(rng) < s.dropout) continue;
      const Eigen::Vector3d ray((u - kW / 2.0) / kF, (v - kH / 2.0) / kF, 1.0);
      const Eigen::Vector3d d = pose.linear() * ray;
      const Eigen::Vector3d o = pose.translation();
      double depth = o.z() / -d.z();  // floor
      auto hit = [&](double z) { return (z - o.z()) / d.z(); };
      const double tt = hit(s.table_height);
      const Eigen::Vector3d pt = o + tt * d;
      if (point_in_polygon(s.table, pt.head<2>())) depth = tt;
      for (const auto& b : s.objects) {
        const double tb = hit(b.top);
        const Eigen::Vector3d pb = o + tb * d;
        if (pb.x() >= b.x0 && pb.x() <= b.x1 && pb.y() >= b.y0 && pb.y() <= b.y1 && tb < depth) depth = tb;
      }
      depth *= 1.0 + noise(rng) / (depth * ray.norm());
      cloud.at(u, v) = (ray * depth).cast<float>();
    }
  }
  return cloud;
}

std::vector<Eigen::Vector2d> l_table() { return {{0, 0}, {1.2, 0}, {1.2, 0.5}, {0.6, 0.5}, {0.6, 1.0}, {0, 1.0}}; }

TEST(TableExtraction, RecoversAConcaveTableWithObjectsOnIt) {
  SyntheticScene s;
  s.table = l_table();
  s.objects = {{0.1, 0.1, 0.3, 0.25, 0.85}, {0.7, 0.15, 0.8, 0.3, 0.95}, {0.2, 0.6, 0.35, 0.8, 0.8}};
  TableExtractionOptions opt;
  opt.min_height = 0.3;  // leave the floor out
  opt.stride = 1;        // samples 1.2 cm apart on the table
  const TableExtractionResult r = extract_table(render(s, 1), camera_to_map(), opt);
  ASSERT_TRUE(r.found);
  EXPECT_FALSE(r.used_convex_fallback);
  EXPECT_NEAR(r.table.height, 0.75, 0.005);
  EXPECT_NEAR(r.plane.z(), 1.0, 1e-3);
  const double area = 0.5 * std::abs(polygon_signed_area2(r.table.polygon));
  // The hull runs through the outermost samples: inside the true border by
  // less than two sample spacings (2.4 cm) along the perimeter of 4.4 m.
  EXPECT_LT(area, 0.9 + 0.01);
  EXPECT_GT(area, 0.9 - 4.4 * 0.024);
  EXPECT_GT(polygon_signed_area2(r.table.polygon), 0.0);  // counter-clockwise
  // Every true corner is close to the extracted border, the notch is outside.
  for (const auto& c : s.table) {
    EXPECT_LT(border_proximity(r.table.polygon, c).distance, 0.04) << c.transpose();
  }
  EXPECT_FALSE(point_in_polygon(r.table.polygon, {0.9, 0.75}));
  EXPECT_TRUE(point_in_polygon(r.table.polygon, {0.3, 0.75}));
  EXPECT_TRUE(point_in_polygon(r.table.polygon, {0.9, 0.25}));
  EXPECT_TRUE(point_in_polygon(r.table.polygon, {0.2, 0.17}));  // under an object: a hole, not a notch
  // Centre: the L's area centroid.
  // (0..1.2)x(0..0.5): area 0.6, centroid (0.6, 0.25); (0..0.6)x(0.5..1): area 0.3, centroid (0.3, 0.75).
  EXPECT_NEAR(r.table.center.x(), (0.6 * 0.6 + 0.3 * 0.3) / 0.9, 0.03);
  EXPECT_NEAR(r.table.center.y(), (0.6 * 0.25 + 0.3 * 0.75) / 0.9, 0.03);
}

TEST(TableExtraction, ConvexHullOfARectangularTable) {
  SyntheticScene s;
  s.table = {{0.1, 0.1}, {1.1, 0.1}, {1.1, 0.9}, {0.1, 0.9}};
  s.table_height = 0.7;
  s.objects = {{0.4, 0.4, 0.6, 0.6, 0.9}};
  TableExtractionOptions opt;
  opt.min_height = 0.3;
  opt.hull = TableHull::kConvex;
  opt.stride = 1;
  const TableExtractionResult r = extract_table(render(s, 2), camera_to_map(), opt);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.table.height, 0.7, 0.005);
  const double area = 0.5 * polygon_signed_area2(r.table.polygon);
  EXPECT_LT(area, 0.8 + 0.01);
  EXPECT_GT(area, 0.8 - 3.6 * 0.024);  // perimeter 3.6 m, as above
  EXPECT_NEAR(r.table.center.x(), 0.6, 0.02);
  EXPECT_NEAR(r.table.center.y(), 0.5, 0.02);
  for (const auto& c : s.table) EXPECT_LT(border_proximity(r.table.polygon, c).distance, 0.03);
}

TEST(TableExtraction, WithoutAHeightRangeTheLargerFloorWins) {
  SyntheticScene s;
  s.table = {{0.4, 0.3}, {0.8, 0.3}, {0.8, 0.7}, {0.4, 0.7}};
  const TableExtractionResult r = extract_table(render(s, 3), camera_to_map(), {});
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.table.height, 0.0, 0.01);
}

TEST(TableExtraction, EmptyCloudFindsNothing) {
  const OrganizedCloud empty(50, 40);  // all NaN
  const TableExtractionResult r = extract_table(empty, camera_to_map(), {});
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.valid_points, 0u);
}

TEST(TableExtraction, InvalidInputThrows) {
  OrganizedCloud bad(10, 10);
  bad.points.resize(7);
  EXPECT_THROW(extract_table(bad, camera_to_map(), {}), std::invalid_argument);
  TableExtractionOptions opt;
  opt.stride = 0;
  EXPECT_THROW(opt.validate(), std::invalid_argument);
  opt = {};
  opt.distance_threshold = -1;
  EXPECT_THROW(opt.validate(), std::invalid_argument);
  opt = {};
  opt.min_height = 2.0;
  opt.max_height = 1.0;
  EXPECT_THROW(opt.validate(), std::invalid_argument);
}

TEST(TableExtraction, SimplificationDropsCollinearVertices) {
  std::vector<Eigen::Vector2d> p{{0, 0}, {0.5, 0.001}, {1, 0}, {1, 1}, {0.5, 1.0}, {0, 1}};
  simplify_polygon(p, 0.005);
  EXPECT_EQ(p.size(), 4u);
  std::vector<Eigen::Vector2d> tri{{0, 0}, {1, 0}, {0.5, 1e-6}};
  simplify_polygon(tri, 1.0);
  EXPECT_EQ(tri.size(), 3u);
}

}  // namespace
}  // namespace features
