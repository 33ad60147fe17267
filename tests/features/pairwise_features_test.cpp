#include "features/pairwise_features.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace features {
namespace {

Table l_table() { return Table::from_polygon({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 0.7); }

OrientedBox box(double x, double y, double z, double dx, double dy, double dz, double yaw) {
  OrientedBox b;
  b.center = {x, y, z};
  b.size = {dx, dy, dz};
  b.yaw = yaw;
  return b;
}

void expect_all_finite(const PairwiseFeatureVector& f) {
  for (int i = 0; i < kPairwiseFeatureCount; ++i) EXPECT_TRUE(std::isfinite(f[i])) << kPairwiseFeatureNames[i];
}

TEST(PairwiseFeatures, NamesFollowTable3) {
  const auto n = pairwise_feature_names();
  ASSERT_EQ(n.size(), 6u);
  EXPECT_EQ(n[kBias], "bias");
  EXPECT_EQ(n[kVolumeRatio], "volume_ratio");
  EXPECT_EQ(n[kHdistCentroids], "hdist_centroids");
  EXPECT_EQ(n[kTableBorderDiff], "table_border_diff");
  EXPECT_EQ(n[kTableCenterDiff], "table_center_diff");
  EXPECT_EQ(n[kTableAngleDiff], "table_angle_diff");
}

TEST(PairwiseFeatures, HandComputedValuesOnTheLShapedTable) {
  // x1: 0.4 x 0.3 x 0.2 at (0.5, 0.4), border 0.4; x2: 0.2 x 0.2 x 0.5 at
  // (1.5, 0.5), border 0.5 (bottom, right and the notch edge tie).
  const OrientedBox b1 = box(0.5, 0.4, 0.8, 0.4, 0.3, 0.2, 0.3);
  const OrientedBox b2 = box(1.5, 0.5, 0.9, 0.2, 0.2, 0.5, 1.0);
  const PairwiseFeatureVector f = pairwise_features(b1, b2, l_table());
  EXPECT_EQ(f[kBias], 1.0);
  EXPECT_NEAR(f[kVolumeRatio], 0.024 / 0.02, 1e-12);
  EXPECT_NEAR(f[kHdistCentroids], std::sqrt(1.01), 1e-12);
  EXPECT_NEAR(f[kTableBorderDiff], 0.4 - 0.5, 1e-12);
  // centre (5/6, 5/6): a = (-1/3, -13/30), b = (2/3, -1/3)
  const double d1 = std::sqrt(1.0 / 9.0 + 169.0 / 900.0);
  const double d2 = std::sqrt(5.0) / 3.0;
  EXPECT_NEAR(f[kTableCenterDiff], d1 - d2, 1e-12);
  // a x b = 1/9 + 26/90 = 0.4, a . b = -2/9 + 13/90 = -7/90: counter-clockwise
  EXPECT_NEAR(f[kTableAngleDiff], std::atan2(0.4, -7.0 / 90.0), 1e-12);
  EXPECT_GT(f[kTableAngleDiff], std::numbers::pi / 2);
}

TEST(PairwiseFeatures, AngleIsPositiveCounterClockwiseSeenFromAbove) {
  const Eigen::Vector2d c(0, 0);
  EXPECT_NEAR(signed_angle_about(c, {1, 0}, {0, 1}), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(signed_angle_about(c, {0, 1}, {1, 0}), -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(signed_angle_about(c, {1, 0}, {-1, 0}), std::numbers::pi, 1e-12);
  EXPECT_NEAR(signed_angle_about(c, {-1, 0}, {1, 0}), std::numbers::pi, 1e-12);
  EXPECT_EQ(signed_angle_about(c, {2, 2}, {1, 1}), 0.0);
}

TEST(PairwiseFeatures, SwappingTheEndpointsChangesTheAsymmetricFeatures) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-0.2, 2.2);
  std::uniform_real_distribution<double> side(0.01, 0.5);
  const Table t = l_table();
  for (int trial = 0; trial < 50; ++trial) {
    const OrientedBox b1 = box(pos(rng), pos(rng), 0.8, side(rng), side(rng), side(rng), 0.1);
    const OrientedBox b2 = box(pos(rng), pos(rng), 0.8, side(rng), side(rng), side(rng), 0.2);
    const auto f = pairwise_features(b1, b2, t);
    const auto g = pairwise_features(b2, b1, t);
    EXPECT_EQ(g[kBias], f[kBias]);
    EXPECT_NEAR(g[kHdistCentroids], f[kHdistCentroids], 1e-12);
    EXPECT_NEAR(g[kVolumeRatio], 1.0 / f[kVolumeRatio], 1e-9 * g[kVolumeRatio]);
    EXPECT_NEAR(g[kTableBorderDiff], -f[kTableBorderDiff], 1e-12);
    EXPECT_NEAR(g[kTableCenterDiff], -f[kTableCenterDiff], 1e-12);
    EXPECT_NEAR(g[kTableAngleDiff], -f[kTableAngleDiff], 1e-12);
  }
}

TEST(PairwiseFeatures, RigidMotionOfTheSceneLeavesThemUnchanged) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> shift(-5.0, 5.0);
  std::uniform_real_distribution<double> pos(-0.2, 2.2);
  std::uniform_real_distribution<double> side(0.01, 0.5);
  const Table t = l_table();
  for (int trial = 0; trial < 50; ++trial) {
    const OrientedBox b1 = box(pos(rng), pos(rng), 0.8, side(rng), side(rng), side(rng), angle(rng));
    const OrientedBox b2 = box(pos(rng), pos(rng), 0.9, side(rng), side(rng), side(rng), angle(rng));
    const double th = angle(rng);
    const Eigen::Vector3d tr(shift(rng), shift(rng), shift(rng));
    const Eigen::Matrix2d r = Eigen::Rotation2Dd(th).toRotationMatrix();
    std::vector<Eigen::Vector2d> poly;
    for (const auto& v : t.polygon) poly.push_back(r * v + tr.head<2>());
    const Table mt = Table::from_polygon(poly, t.height + tr.z());
    auto move = [&](OrientedBox b) {
      b.center.head<2>() = r * b.center.head<2>() + tr.head<2>();
      b.center.z() += tr.z();
      b.yaw += th;
      return b;
    };
    const auto f0 = pairwise_features(b1, b2, t);
    const auto f1 = pairwise_features(move(b1), move(b2), mt);
    for (int i = 0; i < kPairwiseFeatureCount; ++i) {
      double d = f0[i] - f1[i];
      if (i == kTableAngleDiff) d = std::remainder(d, 2 * std::numbers::pi);  // pi ~ -pi
      EXPECT_NEAR(d, 0.0, 1e-9) << kPairwiseFeatureNames[i];
    }
  }
}

TEST(PairwiseFeatures, FastPathAgreesWithTheConvenienceOverload) {
  const Table t = l_table();
  const OrientedBox b1 = box(0.3, 1.2, 0.8, 0.1, 0.2, 0.3, 0.0);
  const OrientedBox b2 = box(1.7, 0.2, 0.8, 0.3, 0.2, 0.1, 0.0);
  const auto f = pairwise_features(b1, unary_features(b1, t), b2, unary_features(b2, t), t);
  EXPECT_EQ(f, pairwise_features(b1, b2, t));
}

TEST(PairwiseFeatures, DegenerateCasesAreFinite) {
  const Table t = l_table();
  const OrientedBox empty = box(0.5, 0.5, 0.8, 0.0, 0.0, 0.0, 0.0);
  const OrientedBox unit = box(0.5, 0.5, 0.8, 1.0, 1.0, 1.0, 0.0);
  // Two empty boxes at the same place.
  const auto same = pairwise_features(empty, empty, t);
  expect_all_finite(same);
  EXPECT_EQ(same[kVolumeRatio], 1.0);
  EXPECT_EQ(same[kHdistCentroids], 0.0);
  EXPECT_EQ(same[kTableAngleDiff], 0.0);
  EXPECT_EQ(same[kTableBorderDiff], 0.0);
  // Empty over unit and back.
  EXPECT_NEAR(pairwise_features(empty, unit, t)[kVolumeRatio], kMinVolume, 1e-18);
  EXPECT_NEAR(pairwise_features(unit, empty, t)[kVolumeRatio], 1.0 / kMinVolume, 1e-3);
  // A centroid exactly at the table centre: no direction, angle 0.
  const OrientedBox at_center = box(5.0 / 6.0, 5.0 / 6.0, 0.8, 0.1, 0.1, 0.1, 0.0);
  const Table c = Table::from_polygon({{0, 0}, {5.0 / 3.0, 0}, {5.0 / 3.0, 5.0 / 3.0}, {0, 5.0 / 3.0}}, 0.7);
  EXPECT_EQ(pairwise_features(at_center, unit, c)[kTableAngleDiff], 0.0);
  // Degenerate polygons and non-finite input.
  expect_all_finite(pairwise_features(unit, empty, Table::from_polygon({}, 0.0)));
  expect_all_finite(pairwise_features(unit, empty, Table::from_polygon({{1, 1}, {2, 2}}, 0.0)));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_all_finite(pairwise_features(box(nan, nan, nan, nan, nan, nan, nan), unit, t));
}

}  // namespace
}  // namespace features
