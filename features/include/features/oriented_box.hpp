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

}  // namespace features
