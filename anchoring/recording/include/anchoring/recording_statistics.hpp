#pragma once
// What a recording contains, computed from its lines (including the
// evaluation-only `truth` fields): frames, tracks, objects per category, the
// local recogniser's top-1 accuracy per group of categories, artifacts and the
// spread of reported positions. Used by `anchoring inspect` and by the
// simulator to report what it wrote, so both can be checked against the
// paper's description of its dataset (Section 5.1, Table 7).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "anchoring/recording.hpp"

namespace anchoring {

/// The categories the paper calls small objects (Table 7, first row).
bool is_small_object_category(const std::string& category);

struct RecordingSummary {
  int recordings = 0;
  std::int64_t frames = 0;
  std::int64_t clouds = 0;
  std::int64_t detections = 0;
  std::int64_t artifact_detections = 0;
  double observation_seconds = 0.0;  // sum over recordings of last - first frame stamp
  std::int64_t tracks = 0;           // distinct track ids (summed over recordings)
  std::int64_t artifact_tracks = 0;  // tracks whose truth is an artifact
  std::int64_t unlabelled_tracks = 0;
  std::int64_t objects = 0;  // distinct truth objects (per recording, summed)
  std::map<std::string, std::int64_t> objects_per_category;
  std::map<std::string, std::int64_t> tracks_per_category;
  // Local recogniser, per track: the category reported most often as top-1
  // over the track's detections (the Loc column of Table 7), against truth.
  std::int64_t small_tracks = 0, small_tracks_correct = 0;
  std::int64_t other_tracks = 0, other_tracks_correct = 0;
  // The same per detection.
  std::int64_t small_detections = 0, small_detections_correct = 0;
  std::int64_t other_detections = 0, other_detections_correct = 0;
  std::int64_t fluents = 0;
  std::int64_t removed = 0;  // objects named by truth lines
  // Largest distance between the mean reported centres of two tracks of the
  // same truth object (localisation error between observations), metres.
  double max_track_spread = 0.0;

  double small_track_accuracy() const;
  double other_track_accuracy() const;
  double total_track_accuracy() const;
  double artifact_track_rate() const;
  void merge(const RecordingSummary& other);
};

/// Accumulates one or more recordings: begin(header), add(item)..., end().
class RecordingStatistics {
 public:
  void begin(const RecordingHeader& header);
  void add(const RecordingItem& item);
  void end();
  const RecordingSummary& summary() const { return summary_; }

 private:
  struct TrackTally {
    std::vector<int> votes;
    std::string object;    // empty = artifact or no truth
    std::string category;  // truth category
    bool artifact = false;
    bool labelled = false;
    Eigen::Vector3d center_sum = Eigen::Vector3d::Zero();
    int count = 0;
  };
  RecordingHeader header_;
  std::unordered_map<std::int64_t, TrackTally> tracks_;
  std::map<std::string, std::string> objects_;  // truth object -> category
  std::optional<double> first_stamp_, last_stamp_;
  RecordingSummary summary_;
};

/// A multi-line, human-readable account of a summary (no trailing newline).
std::string to_text(const RecordingSummary& summary);

}  // namespace anchoring
