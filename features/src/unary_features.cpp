#include "features/unary_features.hpp"

#include <algorithm>
#include <cmath>

#include "features/polygon.hpp"

namespace features {

std::span<const std::string_view> unary_feature_names() { return kUnaryFeatureNames; }

namespace {
double finite_or_zero(double v) { return std::isfinite(v) ? v : 0.0; }
}  // namespace

void box_shape_features(const OrientedBox& box, UnaryFeatureVector& out) {
  const double dx = std::abs(box.size.x());
  const double dy = std::abs(box.size.y());
  const double dz = std::abs(box.size.z());
  const double diag = std::hypot(dx, dy);
  out[kVolume] = finite_or_zero(dx * dy * dz);
  out[kAreaH] = finite_or_zero(dx * dy);
  out[kAreaV] = finite_or_zero(dz * diag);
  out[kElongH] = finite_or_zero(std::max({dx, dy, kMinSide}) / std::max(std::min(dx, dy), kMinSide));
  out[kElongV] = finite_or_zero(dz / std::max(diag, kMinSide));
}

UnaryFeatureVector unary_features(const OrientedBox& box, const Table& table) {
  UnaryFeatureVector f;
  box_shape_features(box, f);
  const Eigen::Vector2d p = box.center.head<2>();
  f[kTableBorderDistance] = finite_or_zero(signed_border_distance(table.polygon, p));
  f[kTableCenterDistance] = finite_or_zero((p - table.center).norm());
  return f;
}

}  // namespace features
