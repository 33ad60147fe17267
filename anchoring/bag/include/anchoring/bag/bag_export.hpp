#pragma once
// Writes a recording directory (format v1) as a ROS 1 bag, the inverse of
// import_bag (docs/anchoring/ros-bags.md).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "anchoring/bag/bag_import.hpp"
#include "anchoring/bag/conventions.hpp"

namespace anchoring::bag {

enum class BagCompression { kNone, kBz2, kLz4 };
/// "none", "bz2", "lz4"; throws std::invalid_argument otherwise.
BagCompression parse_bag_compression(const std::string& name);

struct ExportOptions {
  BagTopics topics;
  std::string map_frame = "map";
  std::string camera_frame = "camera";
  BagCompression compression = BagCompression::kNone;
  /// Added to every stamp (ROS time cannot be negative).
  double time_offset = 0.0;
  /// Write the recording topic (header, fluents, truth); without it a bag
  /// holds only the standard messages.
  bool recording_topic = true;
  std::function<void(const BagProgress&)> progress;  // items of the recording
};

struct ExportSummary {
  std::int64_t frames = 0;
  std::int64_t clouds = 0;
  std::int64_t messages = 0;
};

/// Throws BagError, or RecordingError for a malformed recording.
ExportSummary export_bag(const std::filesystem::path& recording, const std::filesystem::path& bag,
                         const ExportOptions& options = {});

}  // namespace anchoring::bag
