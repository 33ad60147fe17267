#pragma once
// `anchoring run --bag OUT.bag`: the world model of every frame as RViz
// markers in a ROS 1 bag, so RViz or Foxglove replays a run
// (docs/anchoring/ros-bags.md). Per frame, on the markers topic (one
// visualization_msgs/MarkerArray):
//   ns "anchors"  CUBE per anchor (id = anchor id): its box, green while
//                 tracked, grey while untracked;
//   ns "labels"   TEXT_VIEW_FACING per anchor: symbol, CRF class and its probability;
//   ns "context"  LINE_LIST: the scene graph's context edges;
//   ns "camera"   LINE_LIST: the camera frustum;
//   ns "table"    LINE_STRIP: the table outline;
// DELETE markers for the anchors gone since the previous frame; the camera
// transform (map -> camera) on the tf topic.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "anchoring/bag/conventions.hpp"
#include "anchoring/camera.hpp"
#include "anchoring/run_driver.hpp"

namespace anchoring::bag {

struct MarkerBagOptions {
  std::string markers_topic = "/anchoring/world";
  std::string tf_topic = "/tf";
  std::string map_frame = "map";
  std::string camera_frame = "camera";
  /// Scene-graph range of the context edges (m); the system's.
  double context_range = 0.6;
  /// Depth of the drawn frustum (m); NaN: the camera's max depth.
  double frustum_depth = std::nan("");
  /// Added to every stamp (ROS time cannot be negative).
  double time_offset = 0.0;
};

class MarkerBagObserver : public RunObserver {
 public:
  /// Opens the bag for writing (replaced at close()). Throws BagError.
  MarkerBagObserver(const std::filesystem::path& bag, std::vector<std::string> categories,
                    std::optional<CameraIntrinsics> camera, MarkerBagOptions options = {});
  ~MarkerBagObserver() override;
  void on_frame(std::int64_t frame_index, const Frame& frame, const FrameResult& result,
                const AnchoringSystem& system) override;
  /// Finishes the bag; without it the partial bag is removed.
  void close();
  std::int64_t messages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anchoring::bag
