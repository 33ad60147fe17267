#pragma once
// The supporting table top: a simple polygon in the map's x-y plane (not
// necessarily convex, either winding), its centre and the height of its
// surface.

#include <vector>

#include <Eigen/Core>

namespace features {

struct Table {
  std::vector<Eigen::Vector2d> polygon;              // vertices, map frame, metres
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // see compute_center()
  double height = 0.0;                               // z of the table surface, metres

  /// A table from its polygon and height; the centre is the polygon's area
  /// centroid (the vertex mean for a degenerate polygon of zero area).
  static Table from_polygon(std::vector<Eigen::Vector2d> polygon, double height);
};

/// Area centroid of a simple polygon (either winding); the mean of the
/// vertices when its area is zero; the origin for an empty polygon.
Eigen::Vector2d polygon_centroid(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace features
