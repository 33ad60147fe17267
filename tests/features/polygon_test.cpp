#include "features/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include <gtest/gtest.h>

namespace features {
namespace {

// An L shape: unit squares at (0..2)x(0..1) and (0..1)x(1..2); the notch
// (1..2)x(1..2) is outside. Counter-clockwise.
std::vector<Eigen::Vector2d> l_shape() { return {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}; }

TEST(Polygon, SignedAreaOfTheLShapeIsSixForCounterClockwise) {
  auto l = l_shape();
  EXPECT_NEAR(polygon_signed_area2(l), 6.0, 1e-12);
  std::reverse(l.begin(), l.end());
  EXPECT_NEAR(polygon_signed_area2(l), -6.0, 1e-12);
  EXPECT_TRUE(is_proper_polygon(l));
}

TEST(Polygon, LocatesPointsOfAConcavePolygon) {
  const auto l = l_shape();
  EXPECT_EQ(point_location(l, {0.5, 0.5}), PolygonLocation::kInside);
  EXPECT_EQ(point_location(l, {0.5, 1.5}), PolygonLocation::kInside);
  EXPECT_EQ(point_location(l, {1.5, 0.5}), PolygonLocation::kInside);
  EXPECT_EQ(point_location(l, {1.5, 1.5}), PolygonLocation::kOutside);  // the notch
  EXPECT_EQ(point_location(l, {-0.1, 0.5}), PolygonLocation::kOutside);
  EXPECT_EQ(point_location(l, {1.0, 1.5}), PolygonLocation::kOnBorder);
  EXPECT_EQ(point_location(l, {2.0, 0.0}), PolygonLocation::kOnBorder);  // a vertex
  EXPECT_TRUE(point_in_polygon(l, {0.5, 1.5}));
  EXPECT_FALSE(point_in_polygon(l, {1.0, 1.5}));
}

TEST(Polygon, BorderProximityInsideTheUpperArm) {
  // (0.9, 1.8): 0.1 from the edge x = 1 (vertex 3 -> 4, direction +y), 0.2 from the top.
  const BorderProximity b = border_proximity(l_shape(), {0.9, 1.8});
  EXPECT_NEAR(b.distance, 0.1, 1e-12);
  EXPECT_NEAR(b.signed_distance, 0.1, 1e-12);
  EXPECT_EQ(b.edge_index, 3);
  EXPECT_NEAR(b.edge_direction.x(), 0.0, 1e-12);
  EXPECT_NEAR(b.edge_direction.y(), 1.0, 1e-12);
  EXPECT_NEAR(b.nearest_point.x(), 1.0, 1e-12);
  EXPECT_NEAR(b.nearest_point.y(), 1.8, 1e-12);
}

TEST(Polygon, BorderProximityInTheNotchIsNegativeAndTheFirstEdgeWinsATie) {
  // (1.5, 1.5) is 0.5 from edge 2 ((2,1) -> (1,1)) and from edge 3 ((1,1) -> (1,2)).
  const BorderProximity b = border_proximity(l_shape(), {1.5, 1.5});
  EXPECT_NEAR(b.distance, 0.5, 1e-12);
  EXPECT_NEAR(b.signed_distance, -0.5, 1e-12);
  EXPECT_EQ(b.edge_index, 2);
  EXPECT_NEAR(b.edge_direction.x(), -1.0, 1e-12);
  EXPECT_NEAR(b.edge_direction.y(), 0.0, 1e-12);
}

TEST(Polygon, NearestPointBeyondAVertexIsTheVertex) {
  const BorderProximity b = border_proximity(l_shape(), {3.0, -1.0});
  EXPECT_NEAR(b.distance, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(b.signed_distance, -std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(b.nearest_point.x(), 2.0, 1e-12);
  EXPECT_NEAR(b.nearest_point.y(), 0.0, 1e-12);
}

TEST(Polygon, EdgeDirectionFollowsTheWinding) {
  auto l = l_shape();
  std::reverse(l.begin(), l.end());  // clockwise now
  const BorderProximity b = border_proximity(l, {0.9, 1.8});
  EXPECT_NEAR(b.signed_distance, 0.1, 1e-12);
  EXPECT_NEAR(b.edge_direction.y(), -1.0, 1e-12);
}

TEST(Polygon, PointsOnTheBorderHaveSignedDistanceZero) {
  const auto l = l_shape();
  EXPECT_EQ(signed_border_distance(l, {1.0, 1.5}), 0.0);
  EXPECT_EQ(signed_border_distance(l, {0.0, 0.0}), 0.0);
  EXPECT_EQ(signed_border_distance(l, {1.5, 1.0}), 0.0);
}

TEST(Polygon, RepeatedVerticesAreHarmless) {
  const std::vector<Eigen::Vector2d> sq{{0, 0}, {1, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
  const BorderProximity b = border_proximity(sq, {0.5, 0.2});
  EXPECT_NEAR(b.signed_distance, 0.2, 1e-12);
  EXPECT_NEAR(b.edge_direction.norm(), 1.0, 1e-12);
}

TEST(Polygon, EmptyPolygonHasNoBorderAndNoInside) {
  const std::vector<Eigen::Vector2d> none;
  const BorderProximity b = border_proximity(none, {1.0, 2.0});
  EXPECT_EQ(b.distance, 0.0);
  EXPECT_EQ(b.signed_distance, 0.0);
  EXPECT_EQ(b.edge_index, -1);
  EXPECT_EQ(b.edge_direction, Eigen::Vector2d::UnitX());
  EXPECT_EQ(point_location(none, {1.0, 2.0}), PolygonLocation::kOutside);
  EXPECT_FALSE(is_proper_polygon(none));
}

TEST(Polygon, SinglePointPolygonIsItsOwnBorder) {
  const std::vector<Eigen::Vector2d> one{{1.0, 1.0}};
  const BorderProximity b = border_proximity(one, {4.0, 5.0});
  EXPECT_NEAR(b.distance, 5.0, 1e-12);
  EXPECT_NEAR(b.signed_distance, -5.0, 1e-12);
  EXPECT_TRUE(std::isfinite(b.edge_direction.x()));
}

TEST(Polygon, CollinearPolygonHasNoInside) {
  const std::vector<Eigen::Vector2d> line{{0, 0}, {1, 0}, {2, 0}};
  EXPECT_FALSE(is_proper_polygon(line));
  const BorderProximity b = border_proximity(line, {1.0, 0.5});
  EXPECT_NEAR(b.distance, 0.5, 1e-12);
  EXPECT_NEAR(b.signed_distance, -0.5, 1e-12);
  EXPECT_NEAR(std::abs(b.edge_direction.x()), 1.0, 1e-12);
  // All vertices in one place: the border is that point.
  const std::vector<Eigen::Vector2d> dot{{1, 1}, {1, 1}, {1, 1}};
  const BorderProximity d = border_proximity(dot, {1.0, 2.0});
  EXPECT_NEAR(d.distance, 1.0, 1e-12);
  EXPECT_EQ(d.edge_direction, Eigen::Vector2d::UnitX());
}

TEST(Polygon, AgreesWithBruteForceDistanceOnRandomPoints) {
  const auto l = l_shape();
  std::srand(7);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector2d p(-0.5 + 3.0 * std::rand() / RAND_MAX, -0.5 + 3.0 * std::rand() / RAND_MAX);
    // Dense sampling of the border.
    double best = 1e9;
    for (std::size_t e = 0; e < l.size(); ++e) {
      const Eigen::Vector2d a = l[e];
      const Eigen::Vector2d c = l[(e + 1) % l.size()];
      for (int s = 0; s <= 2000; ++s) best = std::min(best, (p - (a + (c - a) * (s / 2000.0))).norm());
    }
    const bool inside =
        (p.x() > 0 && p.x() < 2 && p.y() > 0 && p.y() < 1) || (p.x() > 0 && p.x() < 1 && p.y() > 0 && p.y() < 2);
    const double sd = signed_border_distance(l, p);
    EXPECT_NEAR(std::abs(sd), best, 1e-3);
    if (best > 1e-3) {
      EXPECT_EQ(sd > 0, inside) << p.transpose();
    }
  }
}

}  // namespace
}  // namespace features
