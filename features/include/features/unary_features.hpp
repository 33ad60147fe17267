#pragma once
// The CRF unary features of the paper's Table 2 (Section 4.3.2, Fig. 8): the
// shape and size of an object's bounding box and its position on the table.
//
// Order and names (unary_feature_names()):
//   0 volume                 dx dy dz                          m^3
//   1 area_h                 dx dy                             m^2
//   2 area_v                 dz sqrt(dx^2 + dy^2)              m^2
//   3 elong_h                max(dx, dy) / min(dx, dy)         1 (>= 1)
//   4 elong_v                dz / sqrt(dx^2 + dy^2)            1
//   5 table_border_distance  signed horizontal distance from the box centre to
//                            the table polygon's border: positive inside the
//                            polygon, negative outside, 0 on it      m
//   6 table_center_distance  horizontal distance from the box centre to the
//                            table centre                            m
// dx, dy, dz are the box's side lengths (OrientedBox::size); negative sides are
// taken by absolute value. Yaw and the box's position along z do not enter.
//
// Degenerate input (all results are finite for finite input; a non-finite
// intermediate value is replaced by 0):
// - zero or tiny sides: volume and areas are the plain products (0 for a zero
//   side). The ratio denominators are floored at kMinSide: elong_h =
//   max(dx, dy, kMinSide) / max(min(dx, dy), kMinSide) (1 for a point-like
//   footprint), elong_v = dz / max(sqrt(dx^2 + dy^2), kMinSide).
// - box centre on the polygon border: table_border_distance = 0; outside: < 0.
// - degenerate polygon (fewer than 3 vertices or zero area): it has no inside,
//   so table_border_distance = -(distance to the polyline of its vertices);
//   empty polygon: 0. table_center_distance uses Table::center as given.

#include <array>
#include <span>
#include <string_view>

#include <Eigen/Core>

#include "features/oriented_box.hpp"
#include "features/table.hpp"

namespace features {

/// Floor (metres) for box sides in ratio denominators: boxes smaller than a
/// millimetre are below any sensor's resolution.
inline constexpr double kMinSide = 1e-3;

inline constexpr int kUnaryFeatureCount = 7;
using UnaryFeatureVector = Eigen::Matrix<double, kUnaryFeatureCount, 1>;

/// Indices into UnaryFeatureVector.
enum UnaryFeature : int {
  kVolume = 0,
  kAreaH = 1,
  kAreaV = 2,
  kElongH = 3,
  kElongV = 4,
  kTableBorderDistance = 5,
  kTableCenterDistance = 6,
};

inline constexpr std::array<std::string_view, kUnaryFeatureCount> kUnaryFeatureNames{
    "volume", "area_h", "area_v", "elong_h", "elong_v", "table_border_distance", "table_center_distance"};

/// The names of the unary features, in vector order.
std::span<const std::string_view> unary_feature_names();

/// The shape features only (entries 0-4); entries 5-6 are left untouched.
void box_shape_features(const OrientedBox& box, UnaryFeatureVector& out);

/// All seven Table 2 features of `box` on `table`. Pure, no allocation.
UnaryFeatureVector unary_features(const OrientedBox& box, const Table& table);

}  // namespace features
