#include <cmath>
#include <numbers>
#include <random>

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

OrientedBox box(Eigen::Vector3d c, Eigen::Vector3d size, double yaw) {
  OrientedBox b;
  b.center = c;
  b.size = size;
  b.yaw = yaw;
  return b;
}

TEST(OrientedBox, IntersectionOfAxisAlignedBoxesByHand) {
  // Unit cube at the origin and a 1 x 2 x 0.5 box shifted by (0.5, 0.5, 0.25):
  // footprint overlap [0, 0.5] x [-0.5, 0.5] = 0.5, z overlap [0, 0.5] = 0.5.
  const OrientedBox a = box({0, 0, 0}, {1, 1, 1}, 0.0);
  const OrientedBox b = box({0.5, 0.5, 0.25}, {1, 2, 0.5}, 0.0);
  EXPECT_NEAR(intersection_volume(a, b), 0.25, 1e-12);
  EXPECT_NEAR(intersection_volume(b, a), 0.25, 1e-12);
  EXPECT_NEAR(intersection_over_union(a, b), 0.25 / (1.0 + 1.0 - 0.25), 1e-12);
  EXPECT_NEAR(intersection_over_union(a, a), 1.0, 1e-12);
}

TEST(OrientedBox, IntersectionOfASquareAndItsRotationByHand) {
  // A unit square and the same square turned by 45 degrees overlap in a
  // regular octagon of area 2 (sqrt(2) - 1) = 0.828...
  const OrientedBox a = box({3, -2, 1}, {1, 1, 2}, 0.0);
  const OrientedBox b = box({3, -2, 1}, {1, 1, 2}, std::numbers::pi / 4);
  EXPECT_NEAR(intersection_volume(a, b), 2.0 * (std::sqrt(2.0) - 1.0) * 2.0, 1e-12);
  // A yaw of pi is the same box.
  EXPECT_NEAR(intersection_over_union(a, box({3, -2, 1}, {1, 1, 2}, std::numbers::pi)), 1.0, 1e-12);
}

TEST(OrientedBox, TouchingDisjointAndEmptyBoxesIntersectInNothing) {
  const OrientedBox a = box({0, 0, 0}, {1, 1, 1}, 0.0);
  EXPECT_EQ(intersection_volume(a, box({1, 0, 0}, {1, 1, 1}, 0.0)), 0.0);  // faces touch
  EXPECT_EQ(intersection_volume(a, box({0, 0, 1}, {1, 1, 1}, 0.3)), 0.0);  // one on the other
  EXPECT_EQ(intersection_volume(a, box({5, 5, 0}, {1, 1, 1}, 0.3)), 0.0);  // far apart
  EXPECT_EQ(intersection_volume(a, box({0, 0, 0}, {1, 0, 1}, 0.3)), 0.0);  // flat
  EXPECT_EQ(intersection_over_union(box({0, 0, 0}, {0, 0, 0}, 0.0), box({0, 0, 0}, {0, 0, 0}, 0.0)), 0.0);
}

TEST(OrientedBox, IntersectionMatchesCountingPointsOfAGrid) {
  // Independent truth: the fraction of a fine grid over box a that box b
  // contains, times a's volume.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> side(0.2, 1.5);
  for (int trial = 0; trial < 30; ++trial) {
    const OrientedBox a = box({0, 0, 0}, {side(rng), side(rng), side(rng)}, u(rng) * 3.2);
    const OrientedBox b =
        box({0.6 * u(rng), 0.6 * u(rng), 0.4 * u(rng)}, {side(rng), side(rng), side(rng)}, u(rng) * 3.2);
    const int n = 100;
    int inside = 0;
    const double c = std::cos(a.yaw), s = std::sin(a.yaw);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) {
          const double lx = ((i + 0.5) / n - 0.5) * a.size.x();
          const double ly = ((j + 0.5) / n - 0.5) * a.size.y();
          const double lz = ((k + 0.5) / n - 0.5) * a.size.z();
          inside += b.contains({c * lx - s * ly, s * lx + c * ly, lz});
        }
      }
    }
    const double va = a.size.prod();
    const double estimate = va * inside / (n * n * n);
    // The midpoint grid of 100 cells per side misplaces only cells that a
    // face of b crosses; over these 30 random pairs that stays below 0.6 % of
    // a's volume, while a footprint turned the wrong way, or a clipped
    // polygon with a lost vertex, is off by several per cent or more.
    EXPECT_NEAR(intersection_volume(a, b), estimate, 0.006 * va) << "trial " << trial;
    EXPECT_NEAR(intersection_volume(a, b), intersection_volume(b, a), 1e-12);
    const double iou = intersection_over_union(a, b);
    EXPECT_GE(iou, 0.0);
    EXPECT_LE(iou, 1.0);
  }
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
