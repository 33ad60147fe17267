#pragma once
// Organized point clouds as PCD files (PCL's format): x y z float fields,
// width x height of the camera, NaN where nothing was measured.

#include <filesystem>
#include <stdexcept>
#include <string>

#include "anchoring/camera.hpp"
#include "features/organized_cloud.hpp"

namespace anchoring {

/// A PCD file that cannot be read or does not fit the camera; the message
/// names the file and the problem.
class PointCloudError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Width and height stated by a PCD file's header (reads the header only).
struct PcdSize {
  int width = 0;
  int height = 0;
};
PcdSize read_pcd_size(const std::filesystem::path& path);

/// Reads an organized cloud; throws PointCloudError when the file is missing,
/// unreadable, has no x/y/z fields, or is not camera.width x camera.height.
features::OrganizedCloud read_point_cloud(const std::filesystem::path& path, const CameraIntrinsics& camera);

/// Writes `cloud` as a binary-compressed PCD file via a temporary file and a
/// rename. Throws PointCloudError when the cloud's size does not match the
/// camera or the file cannot be written.
void write_point_cloud(const std::filesystem::path& path, const features::OrganizedCloud& cloud,
                       const CameraIntrinsics& camera);

}  // namespace anchoring
