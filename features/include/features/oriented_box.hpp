#pragma once
// An object's bounding box in the map frame (z up): centre, side lengths along
// the box axes, and rotation (yaw) about the map z axis. The box's own z axis
// is the map's z axis (objects stand upright on the table).

#include <array>

#include <Eigen/Core>

namespace features {

struct OrientedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // metres, map frame
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    // [dx, dy, dz] metres, along the box axes
  double yaw = 0.0;                                  // radians about map z

  /// The eight corners in the map frame: bottom face first (counter-clockwise
  /// seen from above, starting at (-dx/2, -dy/2) in box coordinates), then the
  /// top face in the same order.
  std::array<Eigen::Vector3d, 8> corners() const;
  /// True when `p` (map frame) lies inside or on the box.
  bool contains(const Eigen::Vector3d& p) const;
};

/// Volume (m^3) of the intersection of two boxes: the area of the overlap of
/// their footprints (two rectangles in the x-y plane, each rotated by its own
/// yaw; computed exactly by clipping one convex polygon against the other)
/// times the overlap of their z intervals. Boxes that only touch, or have a
/// side of length 0, intersect in 0. Symmetric in its arguments.
double intersection_volume(const OrientedBox& a, const OrientedBox& b);

/// Intersection over union of two boxes' volumes, in [0, 1]: 1 for two equal
/// boxes of positive volume, 0 for disjoint ones and when both volumes are 0.
double intersection_over_union(const OrientedBox& a, const OrientedBox& b);

}  // namespace features
