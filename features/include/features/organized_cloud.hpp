#pragma once
// An organized point cloud: width x height points indexed like an image
// (row-major, point (u, v) at v * width + u), in the camera optical frame
// (z forward, x right, y down), metres. A point that was not measured has NaN
// coordinates.

#include <cmath>
#include <vector>

#include <Eigen/Core>

namespace features {

struct OrganizedCloud {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> points;  // width * height entries

  OrganizedCloud() = default;
  OrganizedCloud(int w, int h)
      : width(w),
        height(h),
        points(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), Eigen::Vector3f::Constant(std::nanf(""))) {}

  const Eigen::Vector3f& at(int u, int v) const {
    return points[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
  }
  Eigen::Vector3f& at(int u, int v) {
    return points[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
  }
  static bool is_valid(const Eigen::Vector3f& p) { return std::isfinite(p.z()); }
};

}  // namespace features
