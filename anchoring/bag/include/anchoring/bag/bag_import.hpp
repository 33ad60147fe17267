#pragma once
// Reads a ROS 1 bag into a recording directory (format v1,
// docs/anchoring/recording-format.md); the conventions are those of
// docs/anchoring/ros-bags.md.
//
//   anchoring::bag::ImportOptions options;           // topics and frames as documented
//   const auto summary = anchoring::bag::import_bag("run.bag", "recordings/run", options);

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "anchoring/bag/conventions.hpp"

namespace anchoring::bag {

struct BagProgress {
  std::int64_t done = 0;   // messages handled
  std::int64_t total = 0;  // messages to handle
  double seconds = 0.0;    // since the start
};

struct ImportOptions {
  BagTopics topics;
  std::string map_frame = "map";
  /// The camera's optical frame; empty: the frame_id of the first cloud or
  /// camera info message, or "camera" when there is neither.
  std::string camera_frame;
  /// Header fields; empty: from the recording topic's header message, else
  /// (scene) the bag's file name without extension, (categories) the names
  /// in the detection texts in order of first appearance.
  std::optional<std::string> scene;
  std::vector<std::string> categories;
  /// Depth range of the camera (not in sensor_msgs/CameraInfo); empty: the
  /// recording topic's header, else 0.3 and 4.0 m.
  std::optional<double> min_depth, max_depth;
  /// A cloud or table belongs to the frame whose stamp is within this many
  /// seconds of its own.
  double sync_tolerance = 0.005;
  /// A transform may be taken from the nearest sample when the stamp lies up
  /// to this many seconds before the first or after the last (0: no
  /// extrapolation).
  double tf_tolerance = 0.0;
  /// Detection markers in this namespace have no track id; all others carry
  /// the track id as their marker id.
  std::string untracked_namespace = kUntrackedNamespace;
  /// Replace a recording already in the output directory.
  bool force = false;
  /// Called about once a second (and at the end) while reading.
  std::function<void(const BagProgress&)> progress;
};

struct ImportSummary {
  std::int64_t frames = 0;
  std::int64_t detections = 0;
  std::int64_t clouds = 0;
  std::int64_t tables = 0;
  std::int64_t fluents = 0;
  std::int64_t truth_lines = 0;
  std::int64_t clouds_without_frame = 0;  // clouds no detection message matched (skipped)
  std::string scene;
  std::vector<std::string> categories;
  std::string camera_frame;
};

/// Throws BagError (topic, message index, stamp) on anything missing or
/// inconsistent; nothing is left in `out_dir` then.
ImportSummary import_bag(const std::filesystem::path& bag, const std::filesystem::path& out_dir,
                         const ImportOptions& options = {});

}  // namespace anchoring::bag
