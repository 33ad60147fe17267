#pragma once
// The visual replay of an anchoring run (the paper's Figs. 1 and 5): per
// frame, a top view of the table polygon, every anchor's oriented box with
// its CRF label (coloured as correct, wrong or artifact where the recording
// has truth, as tracked or untracked otherwise), the context edges of the
// scene graph and the camera's field of view.
//
// Usage: one ReplayRecorder per run; after AnchoringSystem::process() of each
// frame call add(index, frame, result, system.world()), after each fluent
// add_events(events); at the end write_html() (one self-contained page: the
// frames embedded as JSON, drawn on a canvas by plain JavaScript; it needs no
// server and loads no external resource) and write_png() (the last frame,
// drawn with cairo).
//
// The page (docs/anchoring/replay.md): anchors coloured by their label
// against the recording's truth, labels placed without overlap (leader lines;
// a label with no free place is shown on hover), toggles for context edges,
// labels and out-of-view anchors, a scale bar and map axes, the frame's
// events (clickable), keyboard stepping. Its address fragment
// `#frame=N&edges=0|1&labels=0|1&outofview=0|1&select=ID&keys=K1,K2` sets the
// first frame, the toggles, the selected anchor and keys pressed after load.
// For the browser test it writes into hidden elements what it drew: anchor
// ids (<div id="drawn" data-frame="N">), the number of edges
// (<div id="drawn-edges">), the placed label rectangles ("id x y w h;..." in
// <div id="labels">), the ids whose label found no place
// (<div id="hidden-labels">), the event list (<ol id="events">) and any
// JavaScript error (<pre id="errors">).

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "anchoring/anchoring_system.hpp"
#include "anchoring/camera.hpp"
#include "anchoring/recording.hpp"
#include "anchoring/world_model.hpp"

namespace anchoring {

struct ReplayOptions {
  /// Record every stride-th frame (>= 1); the last frame is always recorded.
  int frame_stride = 1;
  /// Context range (metres) of the scene-graph edges drawn; the system's
  /// AnchoringSystem::context_range().
  double context_range = 0.6;
  /// Length (metres) of the field-of-view wedge; NaN: the camera's max_depth.
  double fov_length = std::numeric_limits<double>::quiet_NaN();
  /// PNG size in pixels (the longer side).
  int png_size = 900;
  /// Title shown on the page.
  std::string title = "anchoring replay";
  /// Throws pgm::OptionsError naming the bad field.
  void validate() const;
};

/// One anchor as drawn in one frame.
struct ReplayAnchor {
  AnchorId id = -1;
  std::string symbol;
  std::string label;         // CRF category name ("" before the first joint recognition)
  double probability = 0.0;  // of `label`
  bool tracked = false;
  /// The truth (Detection::truth) of the last detection associated with the
  /// anchor: its object's category, "" when the recording gave none (or the
  /// anchor has had no detection, e.g. after Find).
  std::string truth;
  /// The last associated detection is an artifact by the truth.
  bool artifact = false;
  /// The box's centre lies in the camera's field-of-view wedge of the frame.
  bool in_view = false;
  std::array<Eigen::Vector2d, 4> corners;  // top view of the box, map frame (m)
};

/// One frame as drawn.
struct ReplayFrame {
  std::int64_t frame = 0;  // 0-based frame count of the run
  double stamp = 0.0;
  std::vector<Eigen::Vector2d> table;  // polygon (last table seen; empty if none yet)
  Eigen::Vector2d camera = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector2d, 2> fov_edges;  // ends of the wedge's two sides
  std::vector<ReplayAnchor> anchors;
  std::vector<std::pair<AnchorId, AnchorId>> edges;  // scene-graph context edges
  int detections = 0;
  /// Events since the previous recorded frame (this frame's, those of frames
  /// skipped by the stride and of fluents in between), in log order.
  std::vector<Event> events;
};

class ReplayRecorder {
 public:
  /// `camera`: the recording's intrinsics (default intrinsics when absent).
  ReplayRecorder(std::vector<std::string> categories, std::optional<CameraIntrinsics> camera,
                 ReplayOptions options = {});

  /// Records the state after the system processed `frame` (`frame_index` is
  /// its 0-based count) with the frame's events and, where the detections
  /// carry truth, each associated anchor's truth. Frames off the stride are
  /// remembered only as the candidate last frame; their events go to the
  /// next recorded frame. `result` may be shorter than the detections.
  void add(std::int64_t frame_index, const Frame& frame, const FrameResult& result, const WorldModel& world);
  /// The same without events or truth.
  void add(std::int64_t frame_index, const Frame& frame, const WorldModel& world);
  /// Events outside a frame (Find from a fluent): shown with the next
  /// recorded frame.
  void add_events(const std::vector<Event>& events);

  /// Frames recorded (including a pending last frame).
  std::vector<ReplayFrame> frames() const;
  /// {"title", "categories", "frames": [...]} (the page's embedded data).
  nlohmann::json to_json() const;
  /// Writes the HTML page through a temporary file renamed into place.
  /// Throws std::runtime_error naming the file on failure.
  void write_html(const std::filesystem::path& path) const;
  /// Writes a PNG of the last recorded frame (std::runtime_error without
  /// frames or on a write failure).
  void write_png(const std::filesystem::path& path) const;

 private:
  ReplayFrame snapshot(std::int64_t frame_index, const Frame& frame, const WorldModel& world) const;

  std::vector<std::string> categories_;
  CameraIntrinsics camera_;
  ReplayOptions options_;
  std::vector<ReplayFrame> frames_;
  std::optional<ReplayFrame> pending_last_;
  std::vector<Eigen::Vector2d> last_table_;
  std::vector<Event> events_since_recorded_;
  struct Truth {
    std::string category;
    bool artifact = false;
  };
  // Filled from each frame's detections (a boundary map, not per message).
  std::unordered_map<AnchorId, Truth> truth_of_anchor_;
};

/// Draws one frame into a PNG file of `size` pixels (longer side) with cairo:
/// the page's view, colours, label placement, axes and scale bar.
void write_replay_png(const ReplayFrame& frame, const std::filesystem::path& path, int size = 900);

}  // namespace anchoring
