#pragma once
// The topic and frame flags shared by `anchoring import-bag` and
// `anchoring export-bag` (docs/anchoring/ros-bags.md).

#include <CLI/CLI.hpp>

#include "anchoring/bag/conventions.hpp"

namespace anchoring_app {

inline void add_bag_topic_flags(CLI::App& cmd, anchoring::bag::BagTopics& t) {
  cmd.add_option("--cloud-topic", t.clouds, "Organized clouds (sensor_msgs/PointCloud2)")->capture_default_str();
  cmd.add_option("--camera-info-topic", t.camera_info, "Camera intrinsics (sensor_msgs/CameraInfo)")
      ->capture_default_str();
  cmd.add_option("--detections-topic", t.detections,
                 "Detections, one array per frame (visualization_msgs/MarkerArray of CUBE markers)")
      ->capture_default_str();
  cmd.add_option("--table-topic", t.table, "Table top (geometry_msgs/PolygonStamped)")->capture_default_str();
  cmd.add_option("--tf-topic", t.tf, "Moving transforms (tf2_msgs/TFMessage)")->capture_default_str();
  cmd.add_option("--tf-static-topic", t.tf_static, "Static transforms (tf2_msgs/TFMessage)")->capture_default_str();
  cmd.add_option("--recording-topic", t.recording,
                 "Header, fluents and ground truth of the recording (std_msgs/String, JSON)")
      ->capture_default_str();
}

}  // namespace anchoring_app
