#pragma once
// Value types of a recording (docs/anchoring/recording-format.md, version 1):
// what a local object recogniser reported over time, with the camera pose
// (the paper, Sections 4.1 and 5.1).

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "anchoring/camera.hpp"
#include "features/oriented_box.hpp"
#include "features/table.hpp"

namespace anchoring {

/// The recording format version this library reads and writes.
inline constexpr int kRecordingFormatVersion = 1;

/// Line 1 of a recording.
struct RecordingHeader {
  std::string scene;                       // recordings of the same scene share it
  std::vector<std::string> categories;     // order of every confidence vector
  std::optional<CameraIntrinsics> camera;  // required when a frame references a cloud
};

/// Ground truth attached to a detection, for evaluation only: the anchoring
/// system never reads it.
struct DetectionTruth {
  std::optional<std::string> object;    // physical object's identity; empty = artifact
  std::optional<std::string> category;  // its category (one of the header's); empty for artifacts
  bool is_artifact() const { return !object.has_value(); }
};

/// One object reported by the local recogniser in one frame.
struct Detection {
  std::optional<std::int64_t> track_id;  // absent when the recogniser does not track
  features::OrientedBox box;             // map frame
  std::vector<double> confidences;       // one per header category, non-negative
  std::optional<DetectionTruth> truth;
};

/// One camera frame: pose, optional table and cloud, the detections.
struct Frame {
  double stamp = 0.0;                    // seconds, strictly increasing over frames
  CameraPose camera_pose;                // optical frame in the map frame
  std::optional<features::Table> table;  // supporting table as seen in this frame
  std::optional<std::string> cloud;      // path relative to the recording directory
  std::vector<Detection> detections;
};

/// External knowledge: an object announced by another module (the paper's Find).
struct FluentLine {
  double stamp = 0.0;
  std::string name;      // the anchor's symbol
  std::string category;  // one of the header's categories
  features::OrientedBox box;
};

/// Evaluation only: objects physically taken away at `stamp`.
struct TruthLine {
  double stamp = 0.0;
  std::vector<std::string> removed;  // truth object identities
};

/// Any line after the header, in file order.
using RecordingItem = std::variant<Frame, FluentLine, TruthLine>;

/// The stamp of any item.
double stamp_of(const RecordingItem& item);

}  // namespace anchoring
