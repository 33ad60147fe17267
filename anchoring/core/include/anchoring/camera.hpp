#pragma once
// The pinhole camera of a recording and its pose in the map frame.

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace anchoring {

/// The largest images a recording or a PCD file may declare: each side at
/// most kMaxImageSide pixels and at most kMaxImagePixels in all (a cloud of
/// that size takes about 400 MB as floats), so that a header alone cannot
/// make a reader allocate more.
inline constexpr int kMaxImageSide = 16384;
inline constexpr long kMaxImagePixels = 1L << 25;

/// Pinhole intrinsics (pixels) and the depth range the sensor measures.
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  double min_depth = 0.3;  // metres
  double max_depth = 4.0;  // metres
};

/// Pose of the camera's optical frame (z forward, x right, y down) in the map
/// frame: p_map = orientation * p_camera + position.
struct CameraPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();

  Eigen::Vector3d to_map(const Eigen::Vector3d& p_camera) const { return orientation * p_camera + position; }
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p_map) const { return orientation.conjugate() * (p_map - position); }
};

/// Pixel coordinates (u right, v down; may lie outside the image) of a point
/// in the camera frame; empty when the point is not in front of the camera.
std::optional<Eigen::Vector2d> project(const CameraIntrinsics& k, const Eigen::Vector3d& p_camera);

/// True when the point (camera frame) projects inside the image and lies
/// within the depth range.
bool in_frustum(const CameraIntrinsics& k, const Eigen::Vector3d& p_camera);

}  // namespace anchoring
