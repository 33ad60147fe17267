#pragma once
// Geometry of a simple polygon in the map's x-y plane (either winding, not
// necessarily convex): point-in-polygon, distance to the border, and the
// border edge nearest to a point. These are the building blocks of the
// table-related features (Tables 2 and 3, Fig. 8).
//
// None of these functions allocates. Degenerate polygons are defined:
// - empty polygon: no point is inside, the border distance is 0, the nearest
//   edge is index -1 with direction (1, 0) and nearest point equal to the query;
// - one vertex: the border is that point;
// - two vertices, or several vertices with zero area (all collinear): the
//   border is the polyline through the vertices (closed back to the first);
//   no point is inside, so the signed distance is never positive;
// - zero-length edges are skipped when an edge direction is needed.
// Results are finite for finite input.

#include <span>

#include <Eigen/Core>

namespace features {

/// Where a point lies relative to a polygon.
enum class PolygonLocation { kInside, kOnBorder, kOutside };

/// The point of a polygon's border nearest to a query point.
struct BorderProximity {
  double distance = 0.0;                                    // unsigned distance to the border, metres (>= 0)
  double signed_distance = 0.0;                             // +distance inside, -distance outside, 0 on the border
  Eigen::Vector2d nearest_point = Eigen::Vector2d::Zero();  // on the border, map frame
  /// Unit direction of the nearest edge, from vertex edge_index to vertex
  /// edge_index + 1 (so it follows the polygon's own winding). When the nearest
  /// border point is a vertex shared by two edges, the edge listed first wins.
  Eigen::Vector2d edge_direction = Eigen::Vector2d::UnitX();
  int edge_index = -1;  // index of the nearest edge's first vertex; -1 for an empty polygon
};

/// Border tolerance of point_location: a point within this distance of the
/// border (metres) counts as on the border.
inline constexpr double kPolygonBorderTolerance = 1e-9;

/// Twice the signed area (positive for counter-clockwise winding).
double polygon_signed_area2(std::span<const Eigen::Vector2d> polygon);

/// True for a polygon with at least three vertices and non-negligible area
/// (relative to its squared extent).
bool is_proper_polygon(std::span<const Eigen::Vector2d> polygon);

/// Inside / on border / outside (even-odd rule; a degenerate polygon has no inside).
PolygonLocation point_location(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p);

/// True when p is strictly inside (not on the border) of a proper polygon.
bool point_in_polygon(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p);

/// The nearest border point, its distance (unsigned and signed) and edge.
BorderProximity border_proximity(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p);

/// Signed distance to the border: positive inside, negative outside, 0 on it.
double signed_border_distance(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p);

}  // namespace features
