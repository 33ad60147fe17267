#include "anchoring/camera.hpp"

namespace anchoring {

std::optional<Eigen::Vector2d> project(const CameraIntrinsics& k, const Eigen::Vector3d& p_camera) {
  if (!(p_camera.z() > 0.0)) return std::nullopt;
  return Eigen::Vector2d(k.fx * p_camera.x() / p_camera.z() + k.cx, k.fy * p_camera.y() / p_camera.z() + k.cy);
}

bool in_frustum(const CameraIntrinsics& k, const Eigen::Vector3d& p_camera) {
  if (p_camera.z() < k.min_depth || p_camera.z() > k.max_depth) return false;
  const auto uv = project(k, p_camera);
  return uv && uv->x() >= -0.5 && uv->x() < k.width - 0.5 && uv->y() >= -0.5 && uv->y() < k.height - 0.5;
}

}  // namespace anchoring
