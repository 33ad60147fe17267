// The only translation unit that includes PCL (it compiles slowly).
#include "anchoring/point_cloud_io.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

namespace anchoring {

namespace {

void check_size(const std::filesystem::path& path, int width, int height, const CameraIntrinsics& camera) {
  if (width != camera.width || height != camera.height) {
    throw PointCloudError("cloud '" + path.string() + "' is " + std::to_string(width) + "x" +
                          std::to_string(height) + " but the camera is " + std::to_string(camera.width) +
                          "x" + std::to_string(camera.height));
  }
}

}  // namespace

PcdSize read_pcd_size(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw PointCloudError("cloud file '" + path.string() + "' does not exist");
  }
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  int data_type = 0;
  unsigned int data_idx = 0;
  if (reader.readHeader(path.string(), header, origin, orientation, version, data_type, data_idx) < 0) {
    throw PointCloudError("cloud file '" + path.string() + "' has no valid PCD header");
  }
  return {static_cast<int>(header.width), static_cast<int>(header.height)};
}

features::OrganizedCloud read_point_cloud(const std::filesystem::path& path, const CameraIntrinsics& camera) {
  const PcdSize size = read_pcd_size(path);
  check_size(path, size.width, size.height, camera);
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  if (reader.read(path.string(), blob) < 0) throw PointCloudError("cannot read cloud file '" + path.string() + "'");
  bool has_x = false, has_y = false, has_z = false;
  for (const auto& f : blob.fields) {
    has_x |= f.name == "x";
    has_y |= f.name == "y";
    has_z |= f.name == "z";
  }
  if (!(has_x && has_y && has_z)) throw PointCloudError("cloud file '" + path.string() + "' has no x y z fields");
  pcl::PointCloud<pcl::PointXYZ> pc;
  pcl::fromPCLPointCloud2(blob, pc);
  check_size(path, static_cast<int>(pc.width), static_cast<int>(pc.height), camera);
  features::OrganizedCloud cloud(camera.width, camera.height);
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    cloud.points[i] = Eigen::Vector3f(pc.points[i].x, pc.points[i].y, pc.points[i].z);
  }
  return cloud;
}

void write_point_cloud(const std::filesystem::path& path, const features::OrganizedCloud& cloud,
                       const CameraIntrinsics& camera) {
  check_size(path, cloud.width, cloud.height, camera);
  if (cloud.points.size() != static_cast<std::size_t>(cloud.width) * static_cast<std::size_t>(cloud.height)) {
    throw PointCloudError("cloud for '" + path.string() + "' has " + std::to_string(cloud.points.size()) +
                          " points, expected width x height");
  }
  pcl::PointCloud<pcl::PointXYZ> pc(static_cast<std::uint32_t>(cloud.width), static_cast<std::uint32_t>(cloud.height));
  pc.is_dense = false;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    pc.points[i] = pcl::PointXYZ(cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z());
  }
  auto temp = path;
  temp += ".tmp";
  if (pcl::io::savePCDFileBinaryCompressed(temp.string(), pc) < 0) {
    std::error_code ec;
    std::filesystem::remove(temp, ec);
    throw PointCloudError("cannot write cloud file '" + path.string() + "'");
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) throw PointCloudError("cannot rename '" + temp.string() + "': " + ec.message());
}

}  // namespace anchoring
