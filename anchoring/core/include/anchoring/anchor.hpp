#pragma once
// An anchor: the system's persistent representation of one physical object
// (Section 4.2 of the paper) and its two states (Fig. 4).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "features/oriented_box.hpp"

namespace anchoring {

/// Fig. 4: an anchor is tracked while the local recogniser reports its object
/// under a track id, untracked otherwise.
enum class AnchorState { kUntracked, kTracked };

std::string to_string(AnchorState s);
/// Parses "tracked" / "untracked"; throws std::invalid_argument otherwise.
AnchorState parse_anchor_state(std::string_view name);

/// Identity of an anchor that stays valid while the anchor lives (indices into
/// the world model change when an anchor is destroyed).
using AnchorId = std::int64_t;
/// Track id of the local recogniser.
using TrackId = std::int64_t;

struct Anchor {
  AnchorId id = -1;
  /// The symbolic name of the object on the blackboard, e.g. "mug1".
  std::string symbol;
  /// Last known pose: position (centroid, map frame, metres) and yaw about the
  /// map z axis (radians). For a recogniser without CAD models the object's
  /// pose is its box's pose (Section 4.4).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  /// Last observed bounding box (map frame).
  features::OrientedBox box;
  /// Confidence vector reported last by the local recogniser (one entry per
  /// category, header order of the recording).
  Eigen::VectorXd confidences;
  /// Category from the CRF (index into the categories; -1 before the first
  /// joint recognition) and its probability (see AnchoringSystem for how it is
  /// computed).
  int category = -1;
  double category_probability = 0.0;
  /// Category of the current (or last) track by the track-category rule of
  /// the system's options (Section 5.4); -1 while unknown.
  int track_category = -1;
  /// Track id while tracked; empty while untracked.
  std::optional<TrackId> track_id;
  /// Track id of the last track (kept after Lose, for evaluation per track).
  std::optional<TrackId> last_track_id;
  AnchorState state = AnchorState::kUntracked;
  /// Time stamps (seconds, recording clock): creation, last observation by
  /// the recogniser, last change of any field.
  double created = 0.0;
  double last_seen = 0.0;
  double last_updated = 0.0;
  /// True for anchors created by Find (external knowledge) that no detection
  /// has reacquired yet.
  bool from_fluent = false;
  /// Consecutive removed-object checks that found the anchor's place empty
  /// (see AnchoringOptions::removal_confirmations); 0 after every observation.
  int removal_evidence = 0;
  /// Consecutive frames in which the anchor was tracked but its track id was
  /// missing (AnchoringOptions::lose_after_missed_frames); 0 after Track.
  int missed_frames = 0;
  /// Consecutive frames without a cloud in which the anchor's box was in full
  /// view, not hidden behind a closer detection, and no detection was
  /// associated with it (negative evidence, NegativeEvidenceOptions); 0
  /// after every observation and on every frame that does not show it.
  int unseen_views = 0;

  /// Per-track statistics behind `track_category`: how often the CRF chose
  /// each class during the current track, and the sum of the log of the
  /// class probabilities over its frames (fused probability). Reset when a
  /// new track starts.
  Eigen::VectorXi track_votes;
  Eigen::VectorXd track_log_probability;
  int track_frames = 0;

  bool tracked() const { return state == AnchorState::kTracked; }
};

}  // namespace anchoring
