#pragma once
// Helpers shared by the bag sources (not installed).

#include <string>

#include <Eigen/Geometry>

#include "anchoring/bag/conventions.hpp"
#include "ros_bag_io.hpp"

namespace anchoring::bag::detail {

inline ros_io::Vector3 to_msg(const Eigen::Vector3d& v) { return ros_io::Vector3{v.x(), v.y(), v.z()}; }
inline ros_io::Quaternion to_msg(const Eigen::Quaterniond& q) { return ros_io::Quaternion{q.x(), q.y(), q.z(), q.w()}; }
inline Eigen::Vector3d from_msg(const ros_io::Vector3& v) { return Eigen::Vector3d(v.x, v.y, v.z); }
inline Eigen::Quaterniond from_msg(const ros_io::Quaternion& q) { return Eigen::Quaterniond(q.w, q.x, q.y, q.z); }

/// A rotation about z by `yaw`.
inline Eigen::Quaterniond yaw_rotation(double yaw) {
  return Eigen::Quaterniond(std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2));
}

/// "topic /x message 3 (stamp 1.500000000 s)".
inline std::string where(const std::string& topic, long long index, long long stamp_ns) {
  return "topic " + topic + " message " + std::to_string(index) + " (stamp " + format_stamp(stamp_ns) + " s)";
}

/// A colour per category index (a qualitative palette).
inline ros_io::Color category_color(int category, float alpha) {
  static const float palette[10][3] = {{0.12f, 0.47f, 0.71f}, {1.00f, 0.50f, 0.05f}, {0.17f, 0.63f, 0.17f},
                                       {0.84f, 0.15f, 0.16f}, {0.58f, 0.40f, 0.74f}, {0.55f, 0.34f, 0.29f},
                                       {0.89f, 0.47f, 0.76f}, {0.50f, 0.50f, 0.50f}, {0.74f, 0.74f, 0.13f},
                                       {0.09f, 0.75f, 0.81f}};
  if (category < 0) return ros_io::Color{0.7f, 0.7f, 0.7f, alpha};
  const auto* c = palette[category % 10];
  return ros_io::Color{c[0], c[1], c[2], alpha};
}

}  // namespace anchoring::bag::detail
