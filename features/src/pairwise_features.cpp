#include "features/pairwise_features.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace features {

std::span<const std::string_view> pairwise_feature_names() { return kPairwiseFeatureNames; }

namespace {
double finite_or_zero(double v) { return std::isfinite(v) ? v : 0.0; }
}  // namespace

double signed_angle_about(const Eigen::Vector2d& center, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2) {
  const Eigen::Vector2d a = p1 - center;
  const Eigen::Vector2d b = p2 - center;
  if (a.squaredNorm() == 0.0 || b.squaredNorm() == 0.0) return 0.0;
  const double cross = a.x() * b.y() - a.y() * b.x();
  const double dot = a.dot(b);
  double angle = std::atan2(cross, dot);
  if (angle <= -std::numbers::pi) angle = std::numbers::pi;
  return finite_or_zero(angle);
}

PairwiseFeatureVector pairwise_features(const OrientedBox& b1, const UnaryFeatureVector& u1, const OrientedBox& b2,
                                        const UnaryFeatureVector& u2, const Table& table) {
  PairwiseFeatureVector f;
  const Eigen::Vector2d p1 = b1.center.head<2>();
  const Eigen::Vector2d p2 = b2.center.head<2>();
  f[kBias] = 1.0;
  f[kVolumeRatio] = finite_or_zero(std::max(u1[kVolume], kMinVolume) / std::max(u2[kVolume], kMinVolume));
  f[kHdistCentroids] = finite_or_zero((p1 - p2).norm());
  f[kTableBorderDiff] = finite_or_zero(u1[kTableBorderDistance] - u2[kTableBorderDistance]);
  f[kTableCenterDiff] = finite_or_zero(u1[kTableCenterDistance] - u2[kTableCenterDistance]);
  f[kTableAngleDiff] = signed_angle_about(table.center, p1, p2);
  return f;
}

PairwiseFeatureVector pairwise_features(const OrientedBox& b1, const OrientedBox& b2, const Table& table) {
  return pairwise_features(b1, unary_features(b1, table), b2, unary_features(b2, table), table);
}

}  // namespace features
