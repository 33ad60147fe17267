// Stand-in when the project is configured with CA_WITH_PCL=OFF: recordings
// without clouds still work; any cloud access fails with a clear message.
#include "anchoring/point_cloud_io.hpp"

namespace anchoring {

namespace {
[[noreturn]] void no_pcl(const std::filesystem::path& path) {
  throw PointCloudError("cannot access cloud '" + path.string() +
                        "': this build has no PCL support (configure with CA_WITH_PCL=ON)");
}
}  // namespace

PcdSize read_pcd_size(const std::filesystem::path& path) { no_pcl(path); }

features::OrganizedCloud read_point_cloud(const std::filesystem::path& path, const CameraIntrinsics&) { no_pcl(path); }

void write_point_cloud(const std::filesystem::path& path, const features::OrganizedCloud&, const CameraIntrinsics&) {
  no_pcl(path);
}

}  // namespace anchoring
