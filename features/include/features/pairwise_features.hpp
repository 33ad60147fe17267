#pragma once
// The CRF pairwise features of the paper's Table 3 (Section 4.3.2, Fig. 8) for
// an edge from object x1 to object x2 (the order matters: see below).
//
// Order and names (pairwise_feature_names()):
//   0 bias               1                                               1
//   1 volume_ratio       volume(x1) / volume(x2)                         1
//   2 hdist_centroids    sqrt((px1 - px2)^2 + (py1 - py2)^2)             m
//   3 table_border_diff  table_border_distance(x1) - table_border_distance(x2)  m
//   4 table_center_diff  table_center_distance(x1) - table_center_distance(x2)  m
//   5 table_angle_diff   signed angle at the table centre pt from the
//                        direction pt->p1 to the direction pt->p2, in
//                        (-pi, pi], positive counter-clockwise seen from
//                        above (map z up): atan2(a x b, a . b) with
//                        a = p1 - pt, b = p2 - pt (horizontal parts)     rad
//
// Swapping the endpoints (x1 <-> x2): bias and hdist_centroids are unchanged,
// volume_ratio becomes its reciprocal, table_border_diff, table_center_diff
// and table_angle_diff change sign (except an angle of exactly pi, which
// stays pi since -pi is mapped to pi).
//
// Degenerate input (all results finite for finite input):
// - zero or tiny volumes: both volumes are floored at kMinVolume before the
//   ratio, so two empty boxes have volume_ratio 1.
// - coincident centroids: hdist_centroids = 0, table_angle_diff = 0.
// - a centroid at the table centre: table_angle_diff = 0 (no direction).
// - the table-related features inherit the unary conventions
//   (unary_features.hpp) for points outside or on the border and for
//   degenerate polygons.

#include <array>
#include <span>
#include <string_view>

#include <Eigen/Core>

#include "features/oriented_box.hpp"
#include "features/table.hpp"
#include "features/unary_features.hpp"

namespace features {

/// Floor for box volumes in volume_ratio: a (1 mm)^3 cube, m^3.
inline constexpr double kMinVolume = kMinSide * kMinSide * kMinSide;

inline constexpr int kPairwiseFeatureCount = 6;
using PairwiseFeatureVector = Eigen::Matrix<double, kPairwiseFeatureCount, 1>;

/// Indices into PairwiseFeatureVector.
enum PairwiseFeature : int {
  kBias = 0,
  kVolumeRatio = 1,
  kHdistCentroids = 2,
  kTableBorderDiff = 3,
  kTableCenterDiff = 4,
  kTableAngleDiff = 5,
};

inline constexpr std::array<std::string_view, kPairwiseFeatureCount> kPairwiseFeatureNames{
    "bias", "volume_ratio", "hdist_centroids", "table_border_diff", "table_center_diff", "table_angle_diff"};

/// The names of the pairwise features, in vector order.
std::span<const std::string_view> pairwise_feature_names();

/// Signed angle at `center` from the direction to p1 to the direction to p2,
/// (-pi, pi], counter-clockwise positive; 0 when either direction is undefined.
double signed_angle_about(const Eigen::Vector2d& center, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2);

/// Table 3 features from the endpoints' boxes and their already computed unary
/// features (u1 = unary_features(b1, table), likewise u2): the fast path for
/// scene graphs, where each node's unary features are computed once.
PairwiseFeatureVector pairwise_features(const OrientedBox& b1, const UnaryFeatureVector& u1, const OrientedBox& b2,
                                        const UnaryFeatureVector& u2, const Table& table);

/// Table 3 features of the edge x1 -> x2 on `table`.
PairwiseFeatureVector pairwise_features(const OrientedBox& b1, const OrientedBox& b2, const Table& table);

}  // namespace features
