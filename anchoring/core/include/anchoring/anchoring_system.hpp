#pragma once
// The context-aware anchoring system (Section 4.2): the per-frame pipeline
// that turns the local recogniser's detections into the persistent world
// model, with an event log of every decision.
//
// Per frame, in the order of Section 4.2:
//  1. Track: a detection whose track id belongs to a tracked anchor updates
//     that anchor.
//  2. Lose: tracked anchors whose track id is absent become untracked. A
//     detection without track id (a recogniser that does not track) is always
//     "new"; then every anchor is untracked here and must be reacquired.
//  3. Reacquire / Discover: the remaining (new) detections against the
//     untracked anchors in the gating region, by Algorithm 1 with the
//     similarity SVM (or the nearest-neighbour baseline).
//  4. Destroy: every untracked anchor left is checked by Algorithm 2 on the
//     frame's cloud (when it has one).
//  5. Joint recognition: the scene graph (Section 4.3.2) -> Table 2/3
//     features -> CRF with the anchors' confidence vectors in the unary
//     (Eq. 7) -> MAP inference (ICM by default) -> anchors relabelled.
// Find (external fluents) is a separate call, made when a fluent arrives.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "anchoring/anchoring_model.hpp"
#include "anchoring/camera.hpp"
#include "anchoring/data_association.hpp"
#include "anchoring/recording.hpp"
#include "anchoring/removed_object_detector.hpp"
#include "anchoring/scene_graph.hpp"
#include "anchoring/world_model.hpp"
#include "features/organized_cloud.hpp"
#include "pgm/crf_graph.hpp"
#include "pgm/methods.hpp"

namespace anchoring {

/// How an anchor's category over a track is decided (Section 5.4).
enum class TrackCategoryRule {
  kMajorityVote,      // the class the CRF reported most often for the track (the paper)
  kFusedProbability,  // argmax of the sum over the track's frames of log P(class)
};
std::string to_string(TrackCategoryRule r);
/// "majority-vote" / "fused-probability"; throws pgm::OptionsError otherwise.
TrackCategoryRule parse_track_category_rule(std::string_view name);

/// Negative evidence without clouds: the detection-based counterpart of
/// Algorithm 2, used on frames that carry no cloud. An anchor whose whole box
/// is in the camera's view (every corner in the frustum and the depth range),
/// that is not hidden behind a closer detection, and with which no detection
/// of the frame is associated, gathers one "unseen view".
struct NegativeEvidenceOptions {
  bool enabled = true;
  /// A tracked anchor is lost after this many consecutive unseen views.
  int lose_after_views = 2;
  /// An untracked anchor is destroyed after this many consecutive unseen
  /// views (a view that does not show the box leaves the count; an
  /// observation clears it).
  int destroy_after_views = 4;
  /// An anchor is hidden when this fraction of the rectangle its box projects
  /// to is covered by the rectangles of the frame's detections whose centres
  /// are closer to the camera (by at least `occluder_depth_margin` metres).
  double hidden_fraction = 0.3;
  double occluder_depth_margin = 0.02;
  /// Intrinsics used when the recording has none (a recording without
  /// clouds need not give them): a 640 x 480 RGB-D camera with a 62 x 49
  /// degree field of view and a 0.3-4 m depth range.
  CameraIntrinsics assumed_camera;
  void validate() const;
};

/// Merging duplicate anchors: two anchors that the evidence says are one
/// object become one. A pair is merged when (1) the horizontal distance of
/// their centroids is at most `max_distance` metres, (2) the similarity
/// s(x, a) of the newer one's observation against the older anchor is below
/// `max_similarity` (negative = "same object", Section 4.2.1), (3) they
/// were never both associated with detections of one frame, and (4) their
/// boxes overlap by `min_overlap` (intersection over union). The older anchor
/// (smaller id) keeps its symbol and takes the newer one's observation and
/// track; the event log has a Merge, the blackboard ends the merged symbol.
struct MergeOptions {
  bool enabled = true;
  /// 0.15 m and an overlap of 0.3: on the study seeds 101 and 3 (never
  /// reported) 5 cm without the overlap test merged 13 pairs, 12 of them two
  /// different objects (a knife on a dish, cutlery side by side); these
  /// merged 2, 1 of them wrong, and left the anchors per object as they were
  /// (docs/anchoring/pipeline.md).
  double max_distance = 0.15;
  double max_similarity = 0.0;
  /// (4) The intersection over union of the two boxes (the observed one
  /// moved by the stop's drift estimate) is at least this. Two different
  /// objects side by side (cutlery along a plate) or one on the other (a
  /// knife on a dish) overlap little; two anchors of one object overlap
  /// much. 0 leaves the test out.
  double min_overlap = 0.3;
  void validate() const;
};

struct AnchoringOptions {
  /// A new detection and an untracked anchor farther apart than this
  /// (metres, 3-D centroid distance) are never associated and get no
  /// similarity (the gating region of Section 4.2.2). The paper gives no
  /// value; localisation errors reach 0.3 m in its data, so 1 m keeps every
  /// plausible anchor and leaves the decision to the SVM while bounding the
  /// pairs. +infinity: all.
  double gating_radius = 1.0;
  /// Algorithm 1's threshold on s(x, a) is 0.3 here, not the SVM's boundary
  /// 0: the signed distance is measured on standardised features, and pairs
  /// of one object seen from two stops (localisation drift, a different
  /// apparent class under the new track id) land just on the "different"
  /// side. On the study seed 101 (never reported) 0.3 raised the right
  /// decisions on new track ids from 89.8 % to 95.8 % and cut the anchors
  /// per object from 1.22 to 1.08 (docs/anchoring/pipeline.md).
  AssociationOptions association{AssociationMethod::kHungarian, 0.3};
  /// Context range of the scene graph. NaN (the default) means the range the
  /// model was trained with (AnchoringModel::context_range).
  double context_range = std::numeric_limits<double>::quiet_NaN();
  RemovedObjectOptions removed_object;
  /// An untracked anchor is destroyed when Algorithm 2 says "removed" on this
  /// many consecutive clouds that show its whole box ("present or occluded"
  /// starts the count again, a box not fully in view leaves it, Reacquire
  /// clears it). 1 is the paper: destroy on the first empty view. 2 gives an
  /// object the recogniser missed for a moment, or one the robot has just
  /// come back to, time to be reacquired (docs/anchoring/pipeline.md).
  int removal_confirmations = 2;
  /// Where an untracked anchor is looked for (Algorithm 2 on frames with a
  /// cloud, negative evidence without one). Its box was measured at an
  /// earlier stop, whose localisation error differs from this one's, so the
  /// object may lie anywhere within that difference of its box. The box is
  /// moved by the stop's drift estimate when the anchor was last seen before
  /// this stop began, and widened by this much (metres) on each horizontal
  /// side. The whole widened box must be in view for the view to count, and
  /// Algorithm 2 counts the points of the widened box (a neighbour within the
  /// tolerance keeps the anchor). 0 widens nothing: Algorithm 2 and the view
  /// test on the (moved) box itself.
  double view_tolerance = 0.0;
  /// Life cycle (Section 4.2, Fig. 4): a tracked anchor whose track id is
  /// missing from a frame stays tracked, and Track resumes when the id comes
  /// back, until the id has been missing for this many consecutive frames;
  /// then Lose. 1 loses on the first missed frame. Meanwhile a new track id
  /// may still claim the anchor through the similarity (the recogniser may
  /// have switched ids), and negative evidence may lose it sooner.
  int lose_after_missed_frames = 10;
  /// A track id that comes back after its anchor was lost is the same
  /// track: the anchor, while untracked, is reacquired directly (a Reacquire
  /// with `returning`), without the similarity.
  bool reacquire_returning_track_ids = true;
  NegativeEvidenceOptions negative_evidence;
  MergeOptions merge;
  /// Localisation drift: the common offset of a frame's new objects against
  /// the candidate anchors, applied to the objects' positions before the
  /// similarity and the gating (and to merging). Kept for the later frames
  /// of the same stop (until the camera moves by `drift_reset_distance`).
  OffsetOptions drift;
  double drift_reset_distance = 0.3;
  /// Run Algorithm 2 on frames that carry a cloud.
  bool detect_removed = true;
  /// Run the CRF. When false, an anchor's category is its local recogniser's
  /// top class (the "Loc" baseline).
  bool joint_recognition = true;
  /// MAP inference method of the CRF and its options; ICM with its default
  /// options as in the paper (Section 4.3.4). The method must compute MAP
  /// assignments (pgm::method_info(...).capabilities.map).
  pgm::SolverSpec inference;
  TrackCategoryRule track_category = TrackCategoryRule::kMajorityVote;
  /// Use the recogniser's track ids. When false every detection is treated
  /// as untracked input (the paper's "no tracking" mode).
  bool use_track_ids = true;
  /// Run every frame through the all-pairs reference computations instead
  /// of the fast path: the gate tested on every object-anchor pair and one
  /// assignment over the whole matrix (associate_gated_dense), the scene
  /// graph and its edges from the test of every pair, and the CRF through
  /// pgm::FactorGraph. The decisions are the same (a test compares both on
  /// the demo recording); the cost per frame grows with the square
  /// (association, graph) and with allocations per factor. For checking the
  /// fast path, not for use.
  bool dense_reference = false;
  /// Throws pgm::OptionsError naming the bad field.
  void validate() const;
};

enum class EventKind { kFind, kTrack, kLose, kReacquire, kDiscover, kDestroy, kRelabel, kMerge };
inline constexpr std::array<EventKind, 8> kEventKinds = {
    EventKind::kFind,     EventKind::kTrack,   EventKind::kLose,    EventKind::kReacquire,
    EventKind::kDiscover, EventKind::kDestroy, EventKind::kRelabel, EventKind::kMerge};
std::string to_string(EventKind k);

/// One decision of the system. Fields that do not apply keep their defaults.
struct Event {
  EventKind kind = EventKind::kTrack;
  double stamp = 0.0;
  std::int64_t frame = -1;  // 0-based frame count; -1 for Find
  AnchorId anchor = -1;
  std::string symbol;
  int detection = -1;  // index into the frame's detections
  std::optional<TrackId> track_id;
  /// Reacquire / Discover: s(x, a) of the pair the assignment proposed (NaN
  /// when there was no candidate), the proposed anchor (-1 none) and the
  /// number of candidate anchors in the gating region.
  double similarity = std::numeric_limits<double>::quiet_NaN();
  AnchorId proposed_anchor = -1;
  int candidates = 0;
  /// Destroy: points found inside the hull (Algorithm 2) and the threshold
  /// they fell short of.
  int points_inside = -1;
  int removal_threshold = -1;
  /// Lose / Destroy by negative evidence: the unseen views that decided it
  /// (0 when it was not negative evidence).
  int unseen_views = 0;
  /// Reacquire of a track id seen before (no similarity was computed).
  bool returning = false;
  /// Merge: `anchor` / `symbol` is the anchor merged away, into this one.
  AnchorId merged_into = -1;
  /// Relabel: the category before and after, and the probability of the new one.
  int old_category = -1;
  int new_category = -1;
  double probability = std::numeric_limits<double>::quiet_NaN();
};

/// What one frame did.
struct FrameResult {
  std::vector<Event> events;
  /// Per detection: the anchor it was associated to and that anchor's
  /// category and probability after joint recognition (the local top class
  /// without it).
  std::vector<AnchorId> anchor_of_detection;
  std::vector<int> category_of_detection;
  std::vector<double> probability_of_detection;
  /// Per detection: the class distribution joint recognition gave it
  /// (conditional of the node given its neighbours' MAP labels; the
  /// normalised confidences without joint recognition).
  std::vector<Eigen::VectorXd> distribution_of_detection;
  int scene_graph_nodes = 0;
  int scene_graph_edges = 0;
  double map_energy = std::numeric_limits<double>::quiet_NaN();
  int map_iterations = 0;
  int removal_checks = 0;  // untracked anchors tested by Algorithm 2
};

class AnchoringSystem {
 public:
  /// `model` must outlive the system. `camera` is needed for removed-object
  /// detection (header.camera of a recording); without it no anchor is
  /// destroyed. Throws pgm::OptionsError on bad options and
  /// std::invalid_argument when the model lacks a trained part the options need.
  AnchoringSystem(const AnchoringModel& model, AnchoringOptions options = {},
                  std::optional<CameraIntrinsics> camera = std::nullopt);

  /// Find: an external fluent creates an untracked anchor with its symbol,
  /// category and box (confidence vector: one-hot of the category). A symbol
  /// that is already anchored is ignored (empty result).
  std::vector<Event> find(const FluentLine& fluent);

  /// Runs the pipeline on one frame. `cloud` (camera frame, the camera's
  /// size) enables removed-object detection for this frame. Detections must
  /// have one confidence per category (std::invalid_argument otherwise).
  FrameResult process(const Frame& frame, const features::OrganizedCloud* cloud = nullptr);

  const WorldModel& world() const { return world_; }
  const AnchoringOptions& options() const { return options_; }
  double context_range() const { return scene_graph_options_.context_range; }
  std::int64_t frames_processed() const { return frame_count_; }

 private:
  void joint_recognition(const Frame& frame, FrameResult& result);
  void update_track_category(Anchor& a, int label, const Eigen::VectorXd& distribution) const;
  const CameraIntrinsics& view_camera() const;
  /// The rectangles the frame's detections project to (detection_rects_).
  void project_detections(const Frame& frame);
  /// Whether the anchor's box is in full view and not hidden behind a closer
  /// detection (after project_detections for this frame).
  bool anchor_visible(const Frame& frame, const Anchor& anchor) const;
  void merge_duplicates(const Frame& frame, std::int64_t frame_index, FrameResult& result);
  static std::uint64_t pair_key(AnchorId a, AnchorId b);

  const AnchoringModel& model_;
  AnchoringOptions options_;
  SceneGraphOptions scene_graph_options_;
  std::optional<CameraIntrinsics> camera_;
  RemovedObjectDetector removed_detector_;
  std::unique_ptr<pgm::MapSolver> solver_;
  WorldModel world_;
  std::optional<features::Table> table_;
  std::int64_t frame_count_ = 0;
  // Pairs of nearby anchors that were associated with detections of one
  // frame (never merged); keys from pair_key.
  std::unordered_set<std::uint64_t> seen_together_;
  // Localisation drift of the current stop and the camera position it was
  // estimated at.
  Eigen::Vector3d drift_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> drift_camera_;
  // The current stop: where the camera was when it began (a move farther
  // than drift_reset_distance begins the next) and the stamp it began at.
  std::optional<Eigen::Vector3d> stop_camera_;
  double stop_start_ = 0.0;
  // Whether the drift estimate belongs to this frame's stop (the camera is
  // within drift_reset_distance of where it was estimated).
  bool drift_holds(const Frame& frame) const;
  // The box an untracked anchor is looked for in this frame (view_tolerance).
  features::OrientedBox view_box(const Frame& frame, const Anchor& anchor) const;
  // Scratch storage reused across frames.
  std::vector<std::pair<TrackId, int>> by_track_, by_last_track_;
  PlanarGrid untracked_grid_;
  std::vector<int> near_;
  std::vector<std::uint64_t> near_bits_;  // all zero between uses (sort_indices)
  std::vector<GatedPair> gated_pairs_;
  std::vector<std::uint32_t> gated_marks_;              // per untracked anchor: within the gating radius of an object
  std::vector<std::array<double, 5>> detection_rects_;  // u0, v0, u1, v1, depth
  PlanarGrid merge_grid_;
  std::vector<Eigen::Vector3d> merge_positions_;
  std::vector<std::pair<int, int>> merge_pairs_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<char> tracked_;
  SceneGraphBuilder scene_graph_builder_;
  SceneGraph scene_graph_;
  pgm::CrfGraph crf_graph_;
  std::optional<pgm::PairwiseInstantiator> instantiator_;
  pgm::PairwiseModel pairwise_;
  std::vector<Eigen::VectorXd> node_distributions_;
  std::vector<Eigen::VectorXd> anchor_distributions_;
  std::vector<features::OrientedBox> node_boxes_;
  std::vector<Eigen::VectorXd> node_confidences_;
};

/// The event as one JSON object (the run command's log line): kind, stamp,
/// frame, anchor id and symbol, and the fields of its kind, with category
/// names from `categories`.
nlohmann::json to_json(const Event& e, const std::vector<std::string>& categories);
/// The world model as JSON: one object per anchor with every Section 4.2 field.
nlohmann::json to_json(const WorldModel& world);

/// The same on the pairwise form, into `out` (reusing its vectors): the
/// same numbers as on the FactorGraph the model was flattened from.
void conditional_distributions(const pgm::PairwiseModel& model, const pgm::Assignment& assignment,
                               std::vector<Eigen::VectorXd>& out);

/// Conditional distribution of every variable of `graph` given the others at
/// `assignment` (P(y_i = l | y_-i), exact for any factor graph): the
/// "probability" of a MAP label that ICM reports.
std::vector<Eigen::VectorXd> conditional_distributions(const pgm::FactorGraph& graph,
                                                       const pgm::Assignment& assignment);

}  // namespace anchoring
