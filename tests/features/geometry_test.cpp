#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "features/oriented_box.hpp"
#include "features/table.hpp"

namespace features {
namespace {

TEST(OrientedBox, CornersOfARotatedBox) {
  OrientedBox b;
  b.center = {1.0, 2.0, 0.5};
  b.size = {2.0, 1.0, 1.0};
  b.yaw = std::numbers::pi / 2;
  const auto c = b.corners();
  // box (-1, -0.5) rotated by 90 degrees -> (0.5, -1)
  EXPECT_NEAR(c[0].x(), 1.5, 1e-12);
  EXPECT_NEAR(c[0].y(), 1.0, 1e-12);
  EXPECT_NEAR(c[0].z(), 0.0, 1e-12);
  EXPECT_NEAR(c[4].z(), 1.0, 1e-12);
  EXPECT_TRUE(b.contains({1.0, 2.9, 0.5}));
  EXPECT_FALSE(b.contains({1.9, 2.0, 0.5}));
}

TEST(Table, CentroidOfAConcavePolygon) {
  // An L shape: unit squares at (0..2)x(0..1) and (0..1)x(1..2); area 3.
  std::vector<Eigen::Vector2d> l{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  const Table t = Table::from_polygon(l, 0.7);
  // centroid = (2 * (1, 0.5) + 1 * (0.5, 1.5)) / 3
  EXPECT_NEAR(t.center.x(), 2.5 / 3.0, 1e-12);
  EXPECT_NEAR(t.center.y(), 2.5 / 3.0, 1e-12);
  std::reverse(l.begin(), l.end());
  EXPECT_NEAR(polygon_centroid(l).x(), 2.5 / 3.0, 1e-12);
}

TEST(Table, DegeneratePolygonFallsBackToTheVertexMean) {
  const std::vector<Eigen::Vector2d> line{{0, 0}, {1, 1}, {2, 2}};
  const Eigen::Vector2d c = polygon_centroid(line);
  EXPECT_NEAR(c.x(), 1.0, 1e-12);
  EXPECT_NEAR(c.y(), 1.0, 1e-12);
  EXPECT_TRUE(polygon_centroid({}).isZero());
}

}  // namespace
}  // namespace features
