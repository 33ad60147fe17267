// PCD clouds through anchoring/point_cloud_io.hpp: the header size, then the
// whole cloud read for a camera of that size.
#include "anchoring/camera.hpp"
#include "anchoring/point_cloud_io.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fuzz::scratch_directory() / "cloud.pcd";
  fuzz::write_file(path, data, size);
  try {
    const anchoring::PcdSize s = anchoring::read_pcd_size(path);
    anchoring::CameraIntrinsics camera;
    camera.width = s.width;
    camera.height = s.height;
    anchoring::read_point_cloud(path, camera);
  } catch (const anchoring::PointCloudError&) {}
  return 0;
}
