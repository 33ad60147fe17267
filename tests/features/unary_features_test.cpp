#include "features/unary_features.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace features {
namespace {

// L-shaped (concave) table: (0..2)x(0..1) plus (0..1)x(1..2); centroid (5/6, 5/6).
Table l_table() { return Table::from_polygon({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 0.7); }

OrientedBox box(double x, double y, double z, double dx, double dy, double dz, double yaw) {
  OrientedBox b;
  b.center = {x, y, z};
  b.size = {dx, dy, dz};
  b.yaw = yaw;
  return b;
}

void expect_all_finite(const UnaryFeatureVector& f) {
  for (int i = 0; i < kUnaryFeatureCount; ++i) EXPECT_TRUE(std::isfinite(f[i])) << kUnaryFeatureNames[i];
}

TEST(UnaryFeatures, NamesFollowTable2) {
  const auto n = unary_feature_names();
  ASSERT_EQ(n.size(), 7u);
  EXPECT_EQ(n[kVolume], "volume");
  EXPECT_EQ(n[kAreaH], "area_h");
  EXPECT_EQ(n[kAreaV], "area_v");
  EXPECT_EQ(n[kElongH], "elong_h");
  EXPECT_EQ(n[kElongV], "elong_v");
  EXPECT_EQ(n[kTableBorderDistance], "table_border_distance");
  EXPECT_EQ(n[kTableCenterDistance], "table_center_distance");
}

TEST(UnaryFeatures, HandComputedValuesOnTheLShapedTable) {
  // 0.4 x 0.3 x 0.2 box at (0.5, 0.4): diagonal 0.5; nearest border y = 0 at 0.4.
  const UnaryFeatureVector f = unary_features(box(0.5, 0.4, 0.8, 0.4, 0.3, 0.2, 0.3), l_table());
  EXPECT_NEAR(f[kVolume], 0.024, 1e-12);
  EXPECT_NEAR(f[kAreaH], 0.12, 1e-12);
  EXPECT_NEAR(f[kAreaV], 0.1, 1e-12);
  EXPECT_NEAR(f[kElongH], 4.0 / 3.0, 1e-12);
  EXPECT_NEAR(f[kElongV], 0.4, 1e-12);
  EXPECT_NEAR(f[kTableBorderDistance], 0.4, 1e-12);
  // (0.5 - 5/6, 0.4 - 5/6) = (-1/3, -13/30)
  EXPECT_NEAR(f[kTableCenterDistance], std::sqrt(1.0 / 9.0 + 169.0 / 900.0), 1e-12);
}

TEST(UnaryFeatures, ElongationIsTheSameForSwappedSides) {
  const auto a = unary_features(box(0.5, 0.5, 0.8, 0.1, 0.3, 0.2, 0.0), l_table());
  const auto b = unary_features(box(0.5, 0.5, 0.8, 0.3, 0.1, 0.2, 0.0), l_table());
  EXPECT_NEAR(a[kElongH], 3.0, 1e-12);
  EXPECT_NEAR(b[kElongH], 3.0, 1e-12);
}

TEST(UnaryFeatures, BoxInTheNotchIsOutsideWithNegativeBorderDistance) {
  const auto f = unary_features(box(1.5, 1.5, 0.8, 0.1, 0.1, 0.1, 0.0), l_table());
  EXPECT_NEAR(f[kTableBorderDistance], -0.5, 1e-12);
  const auto g = unary_features(box(1.0, 1.5, 0.8, 0.1, 0.1, 0.1, 0.0), l_table());
  EXPECT_EQ(g[kTableBorderDistance], 0.0);  // on the border
}

TEST(UnaryFeatures, ZeroAndTinySidesGiveFloorsNotInfinity) {
  const Table t = l_table();
  const auto zero = unary_features(box(0.5, 0.5, 0.8, 0.0, 0.0, 0.0, 0.0), t);
  expect_all_finite(zero);
  EXPECT_EQ(zero[kVolume], 0.0);
  EXPECT_EQ(zero[kAreaH], 0.0);
  EXPECT_EQ(zero[kAreaV], 0.0);
  EXPECT_EQ(zero[kElongH], 1.0);
  EXPECT_EQ(zero[kElongV], 0.0);

  const auto flat = unary_features(box(0.5, 0.5, 0.8, 0.5, 0.0, 0.1, 0.0), t);
  expect_all_finite(flat);
  EXPECT_NEAR(flat[kElongH], 0.5 / kMinSide, 1e-9);
  EXPECT_NEAR(flat[kElongV], 0.1 / 0.5, 1e-12);

  const auto needle = unary_features(box(0.5, 0.5, 0.8, 0.0, 0.0, 0.3, 0.0), t);
  expect_all_finite(needle);
  EXPECT_NEAR(needle[kElongV], 0.3 / kMinSide, 1e-9);

  const auto tiny = unary_features(box(0.5, 0.5, 0.8, 1e-300, 1e-300, 1e-300, 0.0), t);
  expect_all_finite(tiny);
  EXPECT_EQ(tiny[kElongH], 1.0);

  const auto negative = unary_features(box(0.5, 0.5, 0.8, -0.4, 0.3, 0.2, 0.0), t);
  EXPECT_NEAR(negative[kVolume], 0.024, 1e-12);
}

TEST(UnaryFeatures, DegeneratePolygonsHaveDefinedResults) {
  const OrientedBox b = box(0.5, 0.5, 0.8, 0.1, 0.1, 0.1, 0.0);
  const auto empty = unary_features(b, Table::from_polygon({}, 0.7));
  expect_all_finite(empty);
  EXPECT_EQ(empty[kTableBorderDistance], 0.0);
  EXPECT_NEAR(empty[kTableCenterDistance], std::sqrt(0.5), 1e-12);  // centre at the origin

  const auto line = unary_features(b, Table::from_polygon({{0, 0}, {1, 0}, {2, 0}}, 0.7));
  expect_all_finite(line);
  EXPECT_NEAR(line[kTableBorderDistance], -0.5, 1e-12);
  EXPECT_NEAR(line[kTableCenterDistance], std::sqrt(0.5 * 0.5 + 0.5 * 0.5), 1e-12);
}

TEST(UnaryFeatures, NonFiniteInputStillGivesFiniteOutput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  expect_all_finite(unary_features(box(nan, 0.5, 0.8, 0.1, 0.1, 0.1, 0.0), l_table()));
  expect_all_finite(unary_features(box(0.5, 0.5, 0.8, inf, 0.1, 0.1, 0.0), l_table()));
  expect_all_finite(unary_features(box(0.5, 0.5, 0.8, nan, nan, nan, nan), l_table()));
}

TEST(UnaryFeatures, RigidMotionOfTheSceneLeavesThemUnchanged) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> shift(-5.0, 5.0);
  std::uniform_real_distribution<double> pos(-0.2, 2.2);
  std::uniform_real_distribution<double> side(0.01, 0.5);
  const Table t = l_table();
  for (int trial = 0; trial < 50; ++trial) {
    const OrientedBox b = box(pos(rng), pos(rng), 0.8, side(rng), side(rng), side(rng), angle(rng));
    const double th = angle(rng);
    const Eigen::Vector3d tr(shift(rng), shift(rng), shift(rng));
    const Eigen::Matrix2d r = Eigen::Rotation2Dd(th).toRotationMatrix();
    std::vector<Eigen::Vector2d> poly;
    for (const auto& v : t.polygon) poly.push_back(r * v + tr.head<2>());
    const Table moved_table = Table::from_polygon(poly, t.height + tr.z());
    OrientedBox moved = b;
    moved.center.head<2>() = r * b.center.head<2>() + tr.head<2>();
    moved.center.z() += tr.z();
    moved.yaw += th;
    const auto f0 = unary_features(b, t);
    const auto f1 = unary_features(moved, moved_table);
    for (int i = 0; i < kUnaryFeatureCount; ++i) EXPECT_NEAR(f0[i], f1[i], 1e-9) << kUnaryFeatureNames[i];
  }
}

}  // namespace
}  // namespace features
