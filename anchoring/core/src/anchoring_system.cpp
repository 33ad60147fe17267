#include "anchoring/anchoring_system.hpp"

#include <cstdint>
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "anchoring/assignment.hpp"
#include "anchoring/scene_features.hpp"
#include "pgm/crf_graph.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/inference.hpp"
#include "pgm/pairwise_model.hpp"

namespace anchoring {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int argmax(const Eigen::VectorXd& v) {
  if (v.size() == 0) return -1;
  Eigen::Index best = 0;
  v.maxCoeff(&best);
  return static_cast<int>(best);
}

Eigen::VectorXd normalised(const Eigen::VectorXd& c) {
  const double sum = c.sum();
  if (!(sum > 0.0)) return Eigen::VectorXd::Constant(c.size(), c.size() > 0 ? 1.0 / c.size() : 0.0);
  return c / sum;
}

void observe(Anchor& a, const Detection& d, double stamp) {
  a.box = d.box;
  a.position = d.box.center;
  a.yaw = d.box.yaw;
  a.confidences =
      Eigen::Map<const Eigen::VectorXd>(d.confidences.data(), static_cast<Eigen::Index>(d.confidences.size()));
  a.last_seen = stamp;
  a.last_updated = stamp;
  a.removal_evidence = 0;
  a.missed_frames = 0;
  a.unseen_views = 0;
}

// The rectangle (u0, v0, u1, v1) a box projects to, and the depth of its
// centre; empty when a corner is behind the camera.
struct Projection {
  double u0, v0, u1, v1, depth;
  double area() const { return std::max(0.0, u1 - u0) * std::max(0.0, v1 - v0); }
};

std::optional<Projection> project_box(const features::OrientedBox& box, const CameraPose& pose,
                                      const CameraIntrinsics& k, bool& fully_in_view) {
  fully_in_view = true;
  Projection r{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
               -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 0.0};
  for (const auto& c : box.corners()) {
    const Eigen::Vector3d pc = pose.to_camera(c);
    if (!in_frustum(k, pc)) fully_in_view = false;
    const auto uv = project(k, pc);
    if (!uv) return std::nullopt;
    r.u0 = std::min(r.u0, uv->x());
    r.v0 = std::min(r.v0, uv->y());
    r.u1 = std::max(r.u1, uv->x());
    r.v1 = std::max(r.v1, uv->y());
  }
  r.depth = pose.to_camera(box.center).z();
  return r;
}

double overlap_area(const Projection& a, const Projection& b) {
  const double w = std::min(a.u1, b.u1) - std::max(a.u0, b.u0);
  const double h = std::min(a.v1, b.v1) - std::max(a.v0, b.v0);
  return w > 0.0 && h > 0.0 ? w * h : 0.0;
}

void start_track(Anchor& a, int k) {
  a.track_votes = Eigen::VectorXi::Zero(k);
  a.track_log_probability = Eigen::VectorXd::Zero(k);
  a.track_frames = 0;
  a.track_category = -1;
}

std::string category_name(int c, const std::vector<std::string>& categories) {
  return c >= 0 && c < static_cast<int>(categories.size()) ? categories[static_cast<std::size_t>(c)] : std::string();
}

// Sorts distinct non-negative indices. A frame sorts one short list per new
// object (its gated anchors); when the list spans few 64-bit words, marking
// the indices in `bits` and reading the words back in order costs less than
// a comparison sort. `bits` is all zero before and after.
void sort_indices(std::vector<int>& v, std::vector<std::uint64_t>& bits) {
  if (v.size() < 16) {
    std::sort(v.begin(), v.end());
    return;
  }
  const auto [lo_it, hi_it] = std::minmax_element(v.begin(), v.end());
  const auto lo = static_cast<std::size_t>(*lo_it) / 64;
  const auto hi = static_cast<std::size_t>(*hi_it) / 64;
  if (hi - lo + 1 > 4 * v.size()) {
    std::sort(v.begin(), v.end());
    return;
  }
  if (bits.size() <= hi) bits.resize(hi + 1, 0);
  for (int g : v) bits[static_cast<std::size_t>(g) / 64] |= std::uint64_t{1} << (static_cast<unsigned>(g) % 64);
  std::size_t k = 0;
  for (std::size_t w = lo; w <= hi; ++w) {
    for (std::uint64_t word = bits[w]; word != 0; word &= word - 1) {
      v[k++] = static_cast<int>(64 * w + static_cast<std::size_t>(std::countr_zero(word)));
    }
    bits[w] = 0;
  }
}

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// The scene graph by the test of every pair (the reference of
// AnchoringOptions::dense_reference): tracked anchors, then breadth-first
// the untracked ones within range, then every pair of nodes within range.
SceneGraph all_pairs_scene_graph(const std::vector<Eigen::Vector3d>& positions, const std::vector<char>& tracked,
                                 double range) {
  const double r2 = range * range;
  auto within = [r2](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return (a.head<2>() - b.head<2>()).squaredNorm() <= r2;
  };
  const std::size_t n = positions.size();
  SceneGraph sg;
  std::vector<char> in_graph(n, 0);
  for (std::size_t a = 0; a < n; ++a) {
    if (tracked[a]) {
      in_graph[a] = 1;
      sg.anchor_of_node.push_back(static_cast<int>(a));
    }
  }
  for (std::size_t head = 0; head < sg.anchor_of_node.size(); ++head) {
    const Eigen::Vector3d& p = positions[static_cast<std::size_t>(sg.anchor_of_node[head])];
    for (std::size_t a = 0; a < n; ++a) {
      if (!in_graph[a] && within(positions[a], p)) {
        in_graph[a] = 1;
        sg.anchor_of_node.push_back(static_cast<int>(a));
      }
    }
  }
  for (int i = 0; i < sg.num_nodes(); ++i) {
    for (int j = i + 1; j < sg.num_nodes(); ++j) {
      if (within(positions[static_cast<std::size_t>(sg.anchor_of_node[static_cast<std::size_t>(i)])],
                 positions[static_cast<std::size_t>(sg.anchor_of_node[static_cast<std::size_t>(j)])])) {
        sg.edges.emplace_back(i, j);
      }
    }
  }
  return sg;
}

}  // namespace

constexpr pgm::EnumName<TrackCategoryRule> kTrackCategoryRuleNames[] = {
    {TrackCategoryRule::kMajorityVote, "majority-vote"}, {TrackCategoryRule::kFusedProbability, "fused-probability"}};

constexpr pgm::EnumName<EventKind> kEventKindNames[] = {
    {EventKind::kFind, "find"},           {EventKind::kTrack, "track"},       {EventKind::kLose, "lose"},
    {EventKind::kReacquire, "reacquire"}, {EventKind::kDiscover, "discover"}, {EventKind::kDestroy, "destroy"},
    {EventKind::kRelabel, "relabel"},     {EventKind::kMerge, "merge"}};

std::string to_string(TrackCategoryRule r) {
  return std::string(pgm::name_of(kTrackCategoryRuleNames, r, "fused-probability"));
}

TrackCategoryRule parse_track_category_rule(std::string_view name) {
  return pgm::parse_name<pgm::OptionsError>(kTrackCategoryRuleNames, name, "track category rule",
                                            pgm::kExpectedFoundMessage);
}

void NegativeEvidenceOptions::validate() const {
  if (lose_after_views < 1) throw pgm::OptionsError("NegativeEvidenceOptions.lose_after_views must be >= 1");
  if (destroy_after_views < 1) throw pgm::OptionsError("NegativeEvidenceOptions.destroy_after_views must be >= 1");
  if (!(hidden_fraction > 0.0 && hidden_fraction <= 1.0)) {
    throw pgm::OptionsError("NegativeEvidenceOptions.hidden_fraction must be in (0, 1]");
  }
  if (!(occluder_depth_margin >= 0.0) || !std::isfinite(occluder_depth_margin)) {
    throw pgm::OptionsError("NegativeEvidenceOptions.occluder_depth_margin must be finite and >= 0 (metres)");
  }
  const CameraIntrinsics& k = assumed_camera;
  if (k.width < 1 || k.height < 1 || !(k.fx > 0.0) || !(k.fy > 0.0) || !(k.min_depth >= 0.0) ||
      !(k.max_depth > k.min_depth)) {
    throw pgm::OptionsError("NegativeEvidenceOptions.assumed_camera is not a valid camera");
  }
}

void MergeOptions::validate() const {
  if (!(max_distance >= 0.0) || !std::isfinite(max_distance)) {
    throw pgm::OptionsError("MergeOptions.max_distance must be finite and >= 0 (metres)");
  }
  if (std::isnan(max_similarity)) throw pgm::OptionsError("MergeOptions.max_similarity must be a number");
  if (!(min_overlap >= 0.0 && min_overlap <= 1.0))
    throw pgm::OptionsError("MergeOptions.min_overlap must be in [0, 1]");
}

void AnchoringOptions::validate() const {
  if (!(gating_radius > 0.0)) throw pgm::OptionsError("AnchoringOptions.gating_radius must be > 0 (metres)");
  association.validate();
  if (!std::isnan(context_range) && (!(context_range >= 0.0) || !std::isfinite(context_range))) {
    throw pgm::OptionsError("AnchoringOptions.context_range must be NaN (model's) or finite and >= 0 (metres)");
  }
  removed_object.validate();
  if (removal_confirmations < 1) {
    throw pgm::OptionsError("AnchoringOptions.removal_confirmations must be >= 1, got " +
                            std::to_string(removal_confirmations));
  }
  if (!(view_tolerance >= 0.0) || !std::isfinite(view_tolerance)) {
    throw pgm::OptionsError("AnchoringOptions.view_tolerance must be finite and >= 0 (metres)");
  }
  if (lose_after_missed_frames < 1) {
    throw pgm::OptionsError("AnchoringOptions.lose_after_missed_frames must be >= 1, got " +
                            std::to_string(lose_after_missed_frames));
  }
  negative_evidence.validate();
  merge.validate();
  drift.validate();
  if (!(drift_reset_distance > 0.0))
    throw pgm::OptionsError("AnchoringOptions.drift_reset_distance must be > 0 (metres)");
  if (!pgm::supports_map(inference.method())) {
    throw pgm::OptionsError("AnchoringOptions.inference: method " + pgm::to_string(inference.method()) +
                            " does not compute a MAP assignment");
  }
  try {
    inference.validate();
  } catch (const pgm::OptionsError& e) {
    throw pgm::OptionsError(std::string("AnchoringOptions.inference: ") + e.what());
  }
}

std::string to_string(EventKind k) { return std::string(pgm::name_of(kEventKindNames, k)); }

AnchoringSystem::AnchoringSystem(const AnchoringModel& model, AnchoringOptions options,
                                 std::optional<CameraIntrinsics> camera)
    : model_(model),
      options_(std::move(options)),
      camera_(camera),
      removed_detector_(options_.removed_object),
      world_(model.categories) {
  options_.validate();
  scene_graph_options_.context_range =
      std::isnan(options_.context_range) ? model.context_range : options_.context_range;
  scene_graph_options_.validate();
  if (!model_.similarity.trained())
    throw std::invalid_argument("anchoring system: the model has no trained similarity SVM");
  if (model_.similarity.num_categories() != world_.num_categories()) {
    throw std::invalid_argument("anchoring system: the similarity SVM was trained for " +
                                std::to_string(model_.similarity.num_categories()) + " categories, the model has " +
                                std::to_string(world_.num_categories()));
  }
  if (options_.joint_recognition) {
    if (model_.crf.num_node_types() < 1 || model_.crf.node_type(0).num_classes() != world_.num_categories() ||
        model_.crf.find_edge_type(kObjectEdgeType) != 0) {
      throw std::invalid_argument(
          "anchoring system: the model's CRF does not have the scene schema (node type \"object\" "
          "over the categories, edge type \"object_object\")");
    }
    solver_ = pgm::make_map_solver(options_.inference);
    instantiator_.emplace(model_.crf);
  }
}

std::vector<Event> AnchoringSystem::find(const FluentLine& fluent) {
  std::vector<Event> events;
  if (world_.find_symbol(fluent.name) >= 0) return events;
  const auto& cats = world_.categories();
  const int category = static_cast<int>(std::find(cats.begin(), cats.end(), fluent.category) - cats.begin());
  Anchor a;
  a.symbol = fluent.name;
  a.box = fluent.box;
  a.position = fluent.box.center;
  a.yaw = fluent.box.yaw;
  a.confidences = Eigen::VectorXd::Zero(world_.num_categories());
  if (category < world_.num_categories()) {
    a.confidences[category] = 1.0;
    a.category = category;
    a.category_probability = 1.0;
  } else {
    a.confidences.setConstant(1.0 / world_.num_categories());
  }
  a.state = AnchorState::kUntracked;
  a.created = a.last_updated = fluent.stamp;
  a.last_seen = fluent.stamp;
  a.from_fluent = true;
  start_track(a, world_.num_categories());
  const int idx = world_.add(std::move(a), -1);
  Event e;
  e.kind = EventKind::kFind;
  e.stamp = fluent.stamp;
  e.anchor = world_[idx].id;
  e.symbol = world_[idx].symbol;
  e.new_category = world_[idx].category;
  events.push_back(std::move(e));
  return events;
}

FrameResult AnchoringSystem::process(const Frame& frame, const features::OrganizedCloud* cloud) {
  const int k = world_.num_categories();
  const auto nd = frame.detections.size();
  for (std::size_t i = 0; i < nd; ++i) {
    if (frame.detections[i].confidences.size() != static_cast<std::size_t>(k)) {
      throw std::invalid_argument("frame at stamp " + std::to_string(frame.stamp) + ": detection " + std::to_string(i) +
                                  " has " + std::to_string(frame.detections[i].confidences.size()) +
                                  " confidences, expected " + std::to_string(k));
    }
  }
  if (frame.table) table_ = frame.table;
  const std::int64_t frame_index = frame_count_++;
  if (!stop_camera_ || (frame.camera_pose.position - *stop_camera_).norm() > options_.drift_reset_distance) {
    stop_camera_ = frame.camera_pose.position;
    stop_start_ = frame.stamp;
  }
  FrameResult result;
  result.anchor_of_detection.assign(nd, -1);
  auto event = [&](EventKind kind, const Anchor& a) -> Event& {
    Event e;
    e.kind = kind;
    e.stamp = frame.stamp;
    e.frame = frame_index;
    e.anchor = a.id;
    e.symbol = a.symbol;
    result.events.push_back(std::move(e));
    return result.events.back();
  };

  // 1. Track: the detection's track id belongs to a tracked anchor. The
  // anchors by track id (tracked) and by last track id (untracked), sorted by
  // (id, index): the first match in index order, as a scan would find it.
  std::vector<char> matched_anchor(static_cast<std::size_t>(world_.size()), 0);
  std::vector<int> new_detections;
  by_track_.clear();
  by_last_track_.clear();
  if (options_.use_track_ids) {
    for (int a = 0; a < world_.size(); ++a) {
      const Anchor& an = world_[a];
      if (an.tracked() && an.track_id) by_track_.emplace_back(*an.track_id, a);
      if (!an.tracked() && an.last_track_id) by_last_track_.emplace_back(*an.last_track_id, a);
    }
    std::sort(by_track_.begin(), by_track_.end());
    std::sort(by_last_track_.begin(), by_last_track_.end());
  }
  for (std::size_t i = 0; i < nd; ++i) {
    const Detection& d = frame.detections[i];
    int hit = -1;
    bool returning = false;
    if (options_.use_track_ids && d.track_id) {
      const std::pair<TrackId, int> first{*d.track_id, std::numeric_limits<int>::min()};
      const auto t = std::lower_bound(by_track_.begin(), by_track_.end(), first);
      if (t != by_track_.end() && t->first == *d.track_id) hit = t->second;
      // A track id seen before, whose anchor was lost: the same track.
      for (auto u = std::lower_bound(by_last_track_.begin(), by_last_track_.end(), first);
           hit < 0 && options_.reacquire_returning_track_ids && u != by_last_track_.end() && u->first == *d.track_id;
           ++u) {
        if (!matched_anchor[static_cast<std::size_t>(u->second)]) {
          hit = u->second;
          returning = true;
        }
      }
    }
    if (hit < 0) {
      new_detections.push_back(static_cast<int>(i));
      continue;
    }
    Anchor& a = world_[hit];
    observe(a, d, frame.stamp);
    matched_anchor[static_cast<std::size_t>(hit)] = 1;
    result.anchor_of_detection[i] = a.id;
    if (returning) {
      a.state = AnchorState::kTracked;
      a.track_id = d.track_id;
      a.from_fluent = false;
      Event& e = event(EventKind::kReacquire, a);
      e.detection = static_cast<int>(i);
      e.track_id = d.track_id;
      e.returning = true;
      e.proposed_anchor = a.id;
    } else {
      Event& e = event(EventKind::kTrack, a);
      e.detection = static_cast<int>(i);
      e.track_id = d.track_id;
    }
  }
  // Negative evidence needs to know which boxes the camera shows, on frames
  // without a cloud (with one, Algorithm 2 decides).
  const bool negative = options_.negative_evidence.enabled && cloud == nullptr;
  // The anchors present before Discover adds new ones; only those can gather
  // unseen views. Their visibility is computed when needed, below.
  const int before_discover = world_.size();
  auto lose = [&](Anchor& an, int unseen) {
    Event& e = event(EventKind::kLose, an);
    e.track_id = an.track_id;
    e.unseen_views = unseen;
    an.state = AnchorState::kUntracked;
    an.track_id.reset();
    an.missed_frames = 0;
    an.last_updated = frame.stamp;
  };
  // 2. Lose: a tracked anchor whose track id has been missing too long.
  std::vector<char> missed(static_cast<std::size_t>(world_.size()), 0);
  for (int a = 0; a < world_.size(); ++a) {
    Anchor& an = world_[a];
    if (!an.tracked() || matched_anchor[static_cast<std::size_t>(a)]) continue;
    ++an.missed_frames;
    // Without a track id (a recogniser that does not track) nothing can say
    // that a later detection continues the track: lost at once.
    if (!an.track_id || an.missed_frames >= options_.lose_after_missed_frames) {
      lose(an, 0);
    } else {
      missed[static_cast<std::size_t>(a)] = 1;
    }
  }
  // 3. Reacquire / Discover (Algorithm 1): new track ids against the
  // untracked anchors, and the tracked ones whose id is missing, in the
  // gating region.
  if (!new_detections.empty()) {
    std::vector<int> untracked;
    std::vector<Eigen::Vector3d> untracked_pos, object_pos;
    for (int a = 0; a < world_.size(); ++a) {
      if (!world_[a].tracked() || missed[static_cast<std::size_t>(a)]) {
        if (matched_anchor[static_cast<std::size_t>(a)]) continue;
        untracked.push_back(a);
        untracked_pos.push_back(world_[a].position);
      }
    }
    // Localisation drift of this stop: estimated from a burst of new objects,
    // kept for the stop's later frames, forgotten when the camera moves on.
    if (drift_camera_ && !drift_holds(frame)) {
      drift_.setZero();
      drift_camera_.reset();
    }
    if (options_.drift.enabled) {
      std::vector<Eigen::Vector3d> raw;
      std::vector<int> object_classes, anchor_classes;
      for (int i : new_detections) {
        const Detection& d = frame.detections[static_cast<std::size_t>(i)];
        raw.push_back(d.box.center);
        object_classes.push_back(
            static_cast<int>(std::max_element(d.confidences.begin(), d.confidences.end()) - d.confidences.begin()));
      }
      for (int a : untracked) anchor_classes.push_back(argmax(world_[a].confidences));
      if (const auto est = estimate_common_offset(raw, object_classes, untracked_pos, anchor_classes, options_.drift)) {
        drift_ = Eigen::Vector3d(est->offset.x(), est->offset.y(), 0.0);
        drift_camera_ = frame.camera_pose.position;
      }
    }
    for (int i : new_detections)
      object_pos.push_back(frame.detections[static_cast<std::size_t>(i)].box.center + drift_);
    auto similarity_of = [&](std::size_t r, int anchor) {
      const Detection& d = frame.detections[static_cast<std::size_t>(new_detections[r])];
      const Eigen::Map<const Eigen::VectorXd> c(d.confidences.data(), k);
      features::OrientedBox shifted = d.box;
      shifted.center += drift_;
      const Anchor& an = world_[anchor];
      return model_.similarity.similarity(features::SimilarityObject{shifted, c},
                                          features::SimilarityObject{an.box, an.confidences});
    };
    // The pairs within the gating radius (3-D distance) and the candidates,
    // the anchors with at least one, in the order of `untracked`.
    std::vector<int> candidates;
    gated_pairs_.clear();
    const double r2 = options_.gating_radius * options_.gating_radius;
    const bool everything = std::isinf(options_.gating_radius);
    if (!everything && !options_.dense_reference)
      untracked_grid_.build(untracked_pos, options_.gating_radius, /*reach=*/2);
    std::vector<int> column_of(untracked.size(), -1);
    // Pairs whose centres are at least `bound` apart have s >= the threshold
    // (SimilarityModel::distance_bound): the Hungarian assignment accepts no
    // such pair, and they join no component, so only the nearer pairs are
    // listed and compared. Their similarity matters only for the proposal of
    // an object left to Discover, found below from all its gated pairs. The
    // bound holds for the gating distance when each anchor's position is its
    // box centre, as the similarity measures it.
    bool prune =
        !everything && !options_.dense_reference && options_.association.method == AssociationMethod::kHungarian;
    double keep2 = 0.0;
    if (prune) {
      const double bound = model_.similarity.distance_bound(options_.association.threshold);
      prune = std::isfinite(bound);
      for (std::size_t g = 0; prune && g < untracked.size(); ++g) {
        prune = world_[untracked[g]].box.center == untracked_pos[g];
      }
      // A listed pair is within the radius too: d2 <= keep2 means
      // d2 <= r2 and d2 < wider^2.
      const double wider = bound * (1.0 + 1e-9);
      keep2 = std::min(r2, std::nextafter(wider * wider, 0.0));
      gated_marks_.assign(untracked.size(), 0);
    }
    for (std::size_t r = 0; r < object_pos.size(); ++r) {
      near_.clear();
      if (prune) {
        // Every anchor within the radius is a candidate (marked without a
        // branch: about half of the anchors read are within it); the few
        // pairs nearer than the bound are listed.
        const Eigen::Vector3d p = object_pos[r];
        std::uint32_t* const marks = gated_marks_.data();
        untracked_grid_.for_each_candidate_point(p, [&, p, marks, r2, keep2](int g, const Eigen::Vector3d& q) {
          const double d2 = (p - q).squaredNorm();
          marks[g] |= static_cast<std::uint32_t>(d2 <= r2);
          if (d2 <= keep2) near_.push_back(g);
        });
        sort_indices(near_, near_bits_);
      } else if (everything || options_.dense_reference) {
        for (std::size_t g = 0; g < untracked.size(); ++g) {
          if (everything || (object_pos[r] - untracked_pos[g]).squaredNorm() <= r2)
            near_.push_back(static_cast<int>(g));
        }
      } else {
        // Candidates from a planar grid, then the exact 3-D test.
        untracked_grid_.for_each_candidate_point(object_pos[r], [&](int g, const Eigen::Vector3d& q) {
          if ((object_pos[r] - q).squaredNorm() <= r2) near_.push_back(g);
        });
        sort_indices(near_, near_bits_);  // the pairs in (object, anchor) order
      }
      for (int g : near_) {
        column_of[static_cast<std::size_t>(g)] = 0;
        gated_pairs_.push_back({static_cast<int>(r), g, 0.0});
      }
    }
    if (prune) {
      for (std::size_t g = 0; g < untracked.size(); ++g) {
        if (gated_marks_[g] != 0) column_of[g] = 0;
      }
    }
    for (std::size_t g = 0; g < untracked.size(); ++g) {
      if (column_of[g] < 0) continue;
      column_of[g] = static_cast<int>(candidates.size());
      candidates.push_back(untracked[g]);
    }
    // The similarity SVM on the gated pairs only.
    for (GatedPair& p : gated_pairs_) {
      p.similarity = similarity_of(static_cast<std::size_t>(p.object), untracked[static_cast<std::size_t>(p.anchor)]);
      p.anchor = column_of[static_cast<std::size_t>(p.anchor)];
    }
    const int rows = static_cast<int>(new_detections.size());
    const int cols = static_cast<int>(candidates.size());
    AssociationResult assoc = options_.dense_reference
                                  ? associate_gated_dense(rows, cols, gated_pairs_, options_.association)
                                  : associate_gated(rows, cols, gated_pairs_, options_.association);
    if (prune) {
      // The proposal of each object left to Discover, as associate_gated
      // makes it from every gated pair: its most similar gated anchor that no
      // accepted pair took, the first in column order on ties.
      std::vector<char> taken(candidates.size(), 0);
      for (int j : assoc.anchor_of_object) {
        if (j >= 0) taken[static_cast<std::size_t>(j)] = 1;
      }
      for (std::size_t r = 0; r < object_pos.size(); ++r) {
        if (assoc.anchor_of_object[r] >= 0) continue;
        int& proposed = assoc.proposed_anchor_of_object[r];
        double& best = assoc.similarity_of_object[r];
        proposed = -1;
        best = kNaN;
        near_.clear();
        untracked_grid_.for_each_candidate_point(object_pos[r], [&](int g, const Eigen::Vector3d& q) {
          if ((object_pos[r] - q).squaredNorm() <= r2) near_.push_back(g);
        });
        sort_indices(near_, near_bits_);
        for (int g : near_) {
          const int c = column_of[static_cast<std::size_t>(g)];
          if (taken[static_cast<std::size_t>(c)]) continue;
          const double sim = similarity_of(r, untracked[static_cast<std::size_t>(g)]);
          if (!std::isfinite(sim)) {
            throw AssignmentError("association: similarity(" + std::to_string(r) + ", " + std::to_string(c) +
                                  ") is not finite");
          }
          if (proposed < 0 || sim < best) {
            proposed = c;
            best = sim;
          }
        }
      }
    }
    // Ids of the candidates: indices shift once anchors are added.
    std::vector<AnchorId> candidate_ids;
    for (int c : candidates) candidate_ids.push_back(world_[c].id);
    for (std::size_t r = 0; r < new_detections.size(); ++r) {
      const auto di = static_cast<std::size_t>(new_detections[r]);
      const Detection& d = frame.detections[di];
      const int chosen = assoc.anchor_of_object[r];
      const int proposed = assoc.proposed_anchor_of_object[r];
      if (chosen >= 0) {
        const int ai = candidates[static_cast<std::size_t>(chosen)];
        Anchor& an = world_[ai];
        matched_anchor[static_cast<std::size_t>(ai)] = 1;
        missed[static_cast<std::size_t>(ai)] = 0;
        const std::optional<TrackId> track = options_.use_track_ids ? d.track_id : std::nullopt;
        // A new track id starts a new track; without track ids the anchor's
        // whole life counts as one track.
        if ((track && an.last_track_id != track) || an.track_votes.size() != k) start_track(an, k);
        observe(an, d, frame.stamp);
        an.state = AnchorState::kTracked;
        an.track_id = track;
        if (an.track_id) an.last_track_id = an.track_id;
        an.from_fluent = false;
        result.anchor_of_detection[di] = an.id;
        Event& e = event(EventKind::kReacquire, an);
        e.detection = static_cast<int>(di);
        e.track_id = d.track_id;
        e.similarity = assoc.similarity_of_object[r];
        e.proposed_anchor = an.id;
        e.candidates = static_cast<int>(candidates.size());
      } else {
        Anchor an;
        observe(an, d, frame.stamp);
        an.created = frame.stamp;
        an.state = AnchorState::kTracked;
        an.track_id = options_.use_track_ids ? d.track_id : std::nullopt;
        an.last_track_id = an.track_id;
        start_track(an, k);
        const int local = argmax(an.confidences);
        if (!options_.joint_recognition) {
          an.category = local;
        }
        const int idx = world_.add(std::move(an), local);
        matched_anchor.push_back(1);
        missed.push_back(0);
        result.anchor_of_detection[di] = world_[idx].id;
        Event& e = event(EventKind::kDiscover, world_[idx]);
        e.detection = static_cast<int>(di);
        e.track_id = d.track_id;
        e.similarity = assoc.similarity_of_object[r];
        e.proposed_anchor = proposed >= 0 ? candidate_ids[static_cast<std::size_t>(proposed)] : -1;
        e.candidates = static_cast<int>(candidates.size());
      }
    }
  }
  // 4. Destroy: Algorithm 2 on every untracked anchor when the frame has a
  // cloud; negative evidence without one.
  if (options_.detect_removed && cloud != nullptr && camera_) {
    for (int a = 0; a < world_.size();) {
      if (world_[a].tracked()) {
        ++a;
        continue;
      }
      ++result.removal_checks;
      const RemovalResult r = removed_detector_.check(view_box(frame, world_[a]), frame.camera_pose, *camera_, *cloud,
                                                      table_ ? std::optional<double>(table_->height) : std::nullopt);
      // A check that cannot see the whole box neither confirms nor clears.
      if (r.outcome == RemovalCheck::kPresentOrOccluded) world_[a].removal_evidence = 0;
      if (r.outcome == RemovalCheck::kRemoved) ++world_[a].removal_evidence;
      if (r.outcome == RemovalCheck::kRemoved && world_[a].removal_evidence >= options_.removal_confirmations) {
        Event& e = event(EventKind::kDestroy, world_[a]);
        e.points_inside = r.points_inside;
        e.removal_threshold = r.threshold;
        world_.remove(a);
      } else {
        ++a;
      }
    }
  } else if (negative) {
    // Indices of `visible` are those before Discover added anchors; the new
    // ones were just observed. A tracked anchor whose id is missing and whose
    // box the camera shows empty is lost; an untracked one is destroyed.
    std::vector<AnchorId> destroy;
    bool projected = false;
    for (int a = 0; a < before_discover; ++a) {
      Anchor& an = world_[a];
      if (matched_anchor[static_cast<std::size_t>(a)]) continue;
      if (!projected) {
        project_detections(frame);
        projected = true;
      }
      an.unseen_views = anchor_visible(frame, an) ? an.unseen_views + 1 : 0;
      if (an.tracked() && an.unseen_views >= options_.negative_evidence.lose_after_views) {
        lose(an, an.unseen_views);
      } else if (!an.tracked() && options_.detect_removed &&
                 an.unseen_views >= options_.negative_evidence.destroy_after_views) {
        destroy.push_back(an.id);
      }
    }
    for (AnchorId id : destroy) {
      const int a = world_.find_id(id);
      Event& e = event(EventKind::kDestroy, world_[a]);
      e.unseen_views = world_[a].unseen_views;
      world_.remove(a);
    }
  }
  // Merge the duplicates the evidence shows.
  if (options_.merge.enabled) merge_duplicates(frame, frame_index, result);
  // 5. Joint recognition.
  joint_recognition(frame, result);

  result.category_of_detection.assign(nd, -1);
  result.probability_of_detection.assign(nd, kNaN);
  for (std::size_t i = 0; i < nd; ++i) {
    const int a = world_.find_id(result.anchor_of_detection[i]);
    if (a < 0) continue;
    result.category_of_detection[i] = world_[a].category;
    result.probability_of_detection[i] = world_[a].category_probability;
  }
  return result;
}

std::uint64_t AnchoringSystem::pair_key(AnchorId a, AnchorId b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (hi << 32) ^ lo;
}

const CameraIntrinsics& AnchoringSystem::view_camera() const {
  return camera_ ? *camera_ : options_.negative_evidence.assumed_camera;
}

void AnchoringSystem::project_detections(const Frame& frame) {
  const CameraIntrinsics& k = view_camera();
  detection_rects_.clear();
  for (const Detection& d : frame.detections) {
    bool full = false;
    if (auto p = project_box(d.box, frame.camera_pose, k, full)) {
      detection_rects_.push_back({p->u0, p->v0, p->u1, p->v1, p->depth});
    }
  }
}

bool AnchoringSystem::drift_holds(const Frame& frame) const {
  return drift_camera_ && (frame.camera_pose.position - *drift_camera_).norm() <= options_.drift_reset_distance;
}

features::OrientedBox AnchoringSystem::view_box(const Frame& frame, const Anchor& anchor) const {
  features::OrientedBox box = anchor.box;
  // The drift estimate holds for this stop: a box measured at an earlier
  // stop is moved into this stop's frame (the detections of this stop plus
  // drift_ are in the anchors' frame, so an anchor minus drift_ is in this
  // stop's).
  if (drift_holds(frame) && anchor.last_seen < stop_start_) box.center -= drift_;
  box.size.x() += 2.0 * options_.view_tolerance;
  box.size.y() += 2.0 * options_.view_tolerance;
  return box;
}

bool AnchoringSystem::anchor_visible(const Frame& frame, const Anchor& anchor) const {
  const NegativeEvidenceOptions& o = options_.negative_evidence;
  bool full = false;
  // The widened box must be in view; whether it is hidden is asked of the
  // box itself, where the object is expected.
  const features::OrientedBox wide = view_box(frame, anchor);
  if (options_.view_tolerance > 0.0) {
    const auto pw = project_box(wide, frame.camera_pose, view_camera(), full);
    if (!pw || !full) return false;
  }
  features::OrientedBox expected = wide;
  expected.size = anchor.box.size;
  const auto p = project_box(expected, frame.camera_pose, view_camera(), full);
  if (!p || !full || !(p->area() > 0.0)) return false;
  double covered = 0.0;
  for (const auto& r : detection_rects_) {
    const Projection d{r[0], r[1], r[2], r[3], r[4]};
    if (d.depth + o.occluder_depth_margin < p->depth) covered += overlap_area(*p, d);
  }
  return covered < o.hidden_fraction * p->area();
}

void AnchoringSystem::merge_duplicates(const Frame& frame, std::int64_t frame_index, FrameResult& result) {
  const MergeOptions& o = options_.merge;
  const double r2 = o.max_distance * o.max_distance;
  auto close = [&](const Anchor& a, const Anchor& b) {
    return (a.position - b.position).head<2>().squaredNorm() <= r2;
  };
  // An anchor observed now against one that is not: now's positions carry
  // this stop's drift.
  auto close_across = [&](const Anchor& old_anchor, const Anchor& observed) {
    return (old_anchor.position - observed.position - drift_).head<2>().squaredNorm() <= r2;
  };
  // Anchors observed in this frame, by index.
  std::vector<int> observed;
  for (AnchorId id : result.anchor_of_detection) {
    if (id < 0) continue;
    const int a = world_.find_id(id);
    if (a >= 0) observed.push_back(a);
  }
  // Nearby pairs seen together now are never one object (the pairs within
  // max_distance from a planar grid; close() decides as before).
  merge_positions_.clear();
  for (int a : observed) merge_positions_.push_back(world_[a].position);
  pairs_within(merge_positions_, o.max_distance, merge_grid_, merge_pairs_);
  for (const auto& [i, j] : merge_pairs_) {
    const Anchor& a = world_[observed[static_cast<std::size_t>(i)]];
    const Anchor& b = world_[observed[static_cast<std::size_t>(j)]];
    if (a.id != b.id && close(a, b)) seen_together_.insert(pair_key(a.id, b.id));
  }
  // Each anchor observed now against the anchors not observed now that are
  // close to it (candidates from a grid over every anchor, in index order).
  std::vector<char> is_observed(static_cast<std::size_t>(world_.size()), 0);
  for (int a : observed) is_observed[static_cast<std::size_t>(a)] = 1;
  bool grid_built = false;
  std::vector<std::pair<AnchorId, AnchorId>> merges;  // (kept, merged away)
  for (int b : observed) {
    const Anchor& nb = world_[b];
    int best = -1;
    double best_s = o.max_similarity;
    if (!grid_built) {
      merge_positions_.clear();
      for (const Anchor& an : world_.anchors()) merge_positions_.push_back(an.position);
      merge_grid_.build(merge_positions_, o.max_distance);
      grid_built = true;
    }
    near_.clear();
    merge_grid_.for_each_candidate(nb.position + drift_, [&](int a) { near_.push_back(a); });
    std::sort(near_.begin(), near_.end());
    for (int a : near_) {
      if (is_observed[static_cast<std::size_t>(a)]) continue;
      const Anchor& na = world_[a];
      if (!close_across(na, nb) || seen_together_.count(pair_key(na.id, nb.id))) continue;
      features::OrientedBox shifted = nb.box;
      shifted.center += drift_;
      if (o.min_overlap > 0.0 && features::intersection_over_union(shifted, na.box) < o.min_overlap) continue;
      const double s = model_.similarity.similarity(features::SimilarityObject{shifted, nb.confidences},
                                                    features::SimilarityObject{na.box, na.confidences});
      if (s < best_s) {
        best_s = s;
        best = a;
      }
    }
    if (best < 0) continue;
    const Anchor& na = world_[best];
    const bool already = std::any_of(merges.begin(), merges.end(), [&](const auto& m) {
      return m.first == na.id || m.second == na.id || m.first == nb.id || m.second == nb.id;
    });
    if (already) continue;
    merges.emplace_back(std::min(na.id, nb.id), std::max(na.id, nb.id));
  }
  for (const auto& [kept_id, gone_id] : merges) {
    const int ki = world_.find_id(kept_id);
    const int gi = world_.find_id(gone_id);
    Anchor& kept = world_[ki];
    const Anchor& gone = world_[gi];
    // The observed one of the two carries this frame's observation and track.
    const bool gone_is_observed = std::find(result.anchor_of_detection.begin(), result.anchor_of_detection.end(),
                                            gone_id) != result.anchor_of_detection.end();
    if (gone_is_observed) {
      kept.box = gone.box;
      kept.position = gone.position;
      kept.yaw = gone.yaw;
      kept.confidences = gone.confidences;
      kept.state = gone.state;
      kept.track_id = gone.track_id;
      kept.last_track_id = gone.last_track_id;
      kept.last_seen = gone.last_seen;
      kept.track_votes = gone.track_votes;
      kept.track_log_probability = gone.track_log_probability;
      kept.track_frames = gone.track_frames;
      kept.track_category = gone.track_category;
      kept.removal_evidence = 0;
      kept.missed_frames = 0;
      kept.unseen_views = 0;
      kept.from_fluent = false;
      if (kept.category < 0) {
        kept.category = gone.category;
        kept.category_probability = gone.category_probability;
      }
    }
    kept.last_updated = frame.stamp;
    Event e;
    e.kind = EventKind::kMerge;
    e.stamp = frame.stamp;
    e.frame = frame_index;
    e.anchor = gone.id;
    e.symbol = gone.symbol;
    e.merged_into = kept.id;
    e.track_id = gone_is_observed ? gone.track_id : kept.track_id;
    result.events.push_back(std::move(e));
    for (AnchorId& id : result.anchor_of_detection) {
      if (id == gone_id) id = kept_id;
    }
    world_.remove(gi);
  }
}

void AnchoringSystem::update_track_category(Anchor& a, int label, const Eigen::VectorXd& distribution) const {
  const int k = world_.num_categories();
  if (a.track_votes.size() != k) start_track(a, k);
  if (label < 0) return;
  ++a.track_votes[label];
  for (int l = 0; l < k; ++l) a.track_log_probability[l] += std::log(std::max(distribution[l], 1e-300));
  ++a.track_frames;
  if (options_.track_category == TrackCategoryRule::kFusedProbability) {
    a.track_category = argmax(a.track_log_probability);
  } else {
    // Most votes; ties go to the larger fused probability.
    int best = 0;
    for (int l = 1; l < k; ++l) {
      if (a.track_votes[l] > a.track_votes[best] ||
          (a.track_votes[l] == a.track_votes[best] && a.track_log_probability[l] > a.track_log_probability[best])) {
        best = l;
      }
    }
    a.track_category = best;
  }
}

void AnchoringSystem::joint_recognition(const Frame& frame, FrameResult& result) {
  const auto nd = frame.detections.size();
  result.distribution_of_detection.assign(nd, Eigen::VectorXd());
  auto relabel = [&](Anchor& a, int label, double probability) {
    if (label != a.category) {
      Event e;
      e.kind = EventKind::kRelabel;
      e.stamp = frame.stamp;
      e.frame = frame_count_ - 1;
      e.anchor = a.id;
      e.symbol = a.symbol;
      e.old_category = a.category;
      e.new_category = label;
      e.probability = probability;
      result.events.push_back(std::move(e));
      a.category = label;
      a.last_updated = frame.stamp;
    }
    a.category_probability = probability;
  };
  // The distribution of each tracked anchor goes to the detections
  // associated with it.
  auto distributions_out = [&](const std::vector<Eigen::VectorXd>& dist_of_anchor) {
    for (std::size_t i = 0; i < nd; ++i) {
      const int a = world_.find_id(result.anchor_of_detection[i]);
      if (a >= 0 && world_[a].tracked())
        result.distribution_of_detection[i] = dist_of_anchor[static_cast<std::size_t>(a)];
    }
  };

  if (!options_.joint_recognition) {
    node_distributions_.resize(static_cast<std::size_t>(world_.size()));
    for (int a = 0; a < world_.size(); ++a) {
      Anchor& an = world_[a];
      if (!an.tracked()) continue;
      Eigen::VectorXd& dist = node_distributions_[static_cast<std::size_t>(a)];
      dist = normalised(an.confidences);
      const int label = argmax(dist);
      relabel(an, label, dist[label]);
      update_track_category(an, label, dist);
    }
    distributions_out(node_distributions_);
    return;
  }

  positions_.clear();
  tracked_.clear();
  for (const Anchor& a : world_.anchors()) {
    positions_.push_back(a.position);
    tracked_.push_back(a.tracked() ? 1 : 0);
  }
  if (options_.dense_reference) {
    scene_graph_ = all_pairs_scene_graph(positions_, tracked_, scene_graph_options_.context_range);
  } else {
    scene_graph_builder_.build(positions_, tracked_, scene_graph_options_, scene_graph_);
  }
  const SceneGraph& sg = scene_graph_;
  result.scene_graph_nodes = sg.num_nodes();
  result.scene_graph_edges = sg.num_edges();
  if (sg.num_nodes() == 0) return;
  node_boxes_.clear();
  node_confidences_.resize(static_cast<std::size_t>(sg.num_nodes()));
  for (int n = 0; n < sg.num_nodes(); ++n) {
    const Anchor& a = world_[sg.anchor_of_node[static_cast<std::size_t>(n)]];
    node_boxes_.push_back(a.box);
    node_confidences_[static_cast<std::size_t>(n)] = a.confidences;
  }
  const features::Table table = table_.value_or(features::Table{});
  pgm::MapResult map;
  if (options_.dense_reference) {
    // The features' own search for the pairs within range, and the CRF
    // through a FactorGraph.
    SceneFeatureOptions feature_options;
    feature_options.context_range = scene_graph_options_.context_range;
    anchoring::build_scene_graph(table, node_boxes_, node_confidences_, feature_options, crf_graph_);
    const pgm::FactorGraph fg = pgm::instantiate(model_.crf, crf_graph_);
    map = solver_->solve(fg);
    node_distributions_ = conditional_distributions(fg, map.assignment);
  } else {
    anchoring::build_scene_graph(table, node_boxes_, node_confidences_, sg.edges, crf_graph_);
    instantiator_->instantiate(crf_graph_, pairwise_);
    map = solver_->solve(pairwise_);
    conditional_distributions(pairwise_, map.assignment, node_distributions_);
  }
  result.map_energy = map.energy;
  result.map_iterations = map.iterations;
  anchor_distributions_.resize(static_cast<std::size_t>(world_.size()));
  for (int n = 0; n < sg.num_nodes(); ++n) {
    const int ai = sg.anchor_of_node[static_cast<std::size_t>(n)];
    Anchor& a = world_[ai];
    const int label = map.assignment[static_cast<std::size_t>(n)];
    const Eigen::VectorXd& d = node_distributions_[static_cast<std::size_t>(n)];
    relabel(a, label, d[label]);
    if (a.tracked()) {
      update_track_category(a, label, d);
      anchor_distributions_[static_cast<std::size_t>(ai)] = d;
    }
  }
  // Every tracked anchor is a node, so each gets its distribution.
  distributions_out(anchor_distributions_);
}

void conditional_distributions(const pgm::PairwiseModel& model, const pgm::Assignment& assignment,
                               std::vector<Eigen::VectorXd>& out) {
  if (assignment.size() != static_cast<std::size_t>(model.num_variables())) {
    throw std::invalid_argument("conditional distributions: " + std::to_string(assignment.size()) + " labels for " +
                                std::to_string(model.num_variables()) + " variables");
  }
  out.resize(static_cast<std::size_t>(model.num_variables()));
  const std::vector<double>& oriented = model.oriented_pairwise();
  for (pgm::VarIndex v = 0; v < model.num_variables(); ++v) {
    const int k = model.cardinality(v);
    Eigen::VectorXd& p = out[static_cast<std::size_t>(v)];
    p.resize(k);
    // The unary, then the edges in order: the sums of the factor-graph form.
    const std::span<const double> u = model.unary(v);
    for (int l = 0; l < k; ++l) p[l] = 0.0 + u[static_cast<std::size_t>(l)];
    for (const pgm::PairwiseModel::Incidence& inc : model.incident(v)) {
      const int other = assignment[static_cast<std::size_t>(inc.other)];
      const std::size_t base =
          static_cast<std::size_t>(inc.table) + static_cast<std::size_t>(k) * static_cast<std::size_t>(other);
      for (int l = 0; l < k; ++l) p[l] += oriented[base + static_cast<std::size_t>(l)];
    }
    const double m = p.maxCoeff();
    if (!std::isfinite(m)) {
      p.setConstant(1.0 / k);
    } else {
      p = (p.array() - m).exp().matrix();
      p /= p.sum();
    }
  }
}

std::vector<Eigen::VectorXd> conditional_distributions(const pgm::FactorGraph& graph,
                                                       const pgm::Assignment& assignment) {
  graph.check_assignment(assignment);
  std::vector<Eigen::VectorXd> out(static_cast<std::size_t>(graph.num_variables()));
  for (pgm::VarIndex v = 0; v < graph.num_variables(); ++v) {
    const int k = graph.cardinality(v);
    Eigen::VectorXd score = Eigen::VectorXd::Zero(k);
    const int own = assignment[static_cast<std::size_t>(v)];
    for (const pgm::FactorSlot& slot : graph.factors_of(v)) {
      const pgm::Factor& f = graph.factor(slot.factor);
      const std::size_t stride = f.stride(slot.position);
      const std::size_t base = f.index_of(assignment) - static_cast<std::size_t>(own) * stride;
      for (int l = 0; l < k; ++l)
        score[l] += f.log_table()[static_cast<Eigen::Index>(base + static_cast<std::size_t>(l) * stride)];
    }
    const double m = score.maxCoeff();
    Eigen::VectorXd p(k);
    if (!std::isfinite(m)) {
      p.setConstant(1.0 / k);
    } else {
      p = (score.array() - m).exp().matrix();
      p /= p.sum();
    }
    out[static_cast<std::size_t>(v)] = std::move(p);
  }
  return out;
}

nlohmann::json to_json(const Event& e, const std::vector<std::string>& categories) {
  nlohmann::json j;
  j["kind"] = to_string(e.kind);
  j["stamp"] = e.stamp;
  if (e.frame >= 0) j["frame"] = e.frame;
  j["anchor"] = e.anchor;
  j["symbol"] = e.symbol;
  if (e.detection >= 0) j["detection"] = e.detection;
  if (e.track_id) j["track_id"] = *e.track_id;
  switch (e.kind) {
    case EventKind::kReacquire:
    case EventKind::kDiscover:
      if (e.returning) j["returning"] = true;
      j["similarity"] = finite_or_null(e.similarity);
      j["proposed_anchor"] = e.proposed_anchor >= 0 ? nlohmann::json(e.proposed_anchor) : nlohmann::json(nullptr);
      j["candidates"] = e.candidates;
      break;
    case EventKind::kDestroy:
      if (e.unseen_views > 0) {
        j["unseen_views"] = e.unseen_views;
      } else {
        j["points_inside"] = e.points_inside;
        j["threshold"] = e.removal_threshold;
      }
      break;
    case EventKind::kLose:
      if (e.unseen_views > 0) j["unseen_views"] = e.unseen_views;
      break;
    case EventKind::kMerge: j["merged_into"] = e.merged_into; break;
    case EventKind::kRelabel:
      j["from"] =
          e.old_category >= 0 ? nlohmann::json(category_name(e.old_category, categories)) : nlohmann::json(nullptr);
      j["to"] = category_name(e.new_category, categories);
      j["probability"] = finite_or_null(e.probability);
      break;
    case EventKind::kFind:
      j["category"] =
          e.new_category >= 0 ? nlohmann::json(category_name(e.new_category, categories)) : nlohmann::json(nullptr);
      break;
    default: break;
  }
  return j;
}

nlohmann::json to_json(const WorldModel& world) {
  nlohmann::json anchors = nlohmann::json::array();
  const auto& cats = world.categories();
  for (const Anchor& a : world.anchors()) {
    nlohmann::json j;
    j["id"] = a.id;
    j["symbol"] = a.symbol;
    j["state"] = to_string(a.state);
    j["position"] = {a.position.x(), a.position.y(), a.position.z()};
    j["yaw"] = a.yaw;
    j["box"] = {{"center", {a.box.center.x(), a.box.center.y(), a.box.center.z()}},
                {"size", {a.box.size.x(), a.box.size.y(), a.box.size.z()}},
                {"yaw", a.box.yaw}};
    j["confidences"] = std::vector<double>(a.confidences.data(), a.confidences.data() + a.confidences.size());
    j["category"] = a.category >= 0 ? nlohmann::json(category_name(a.category, cats)) : nlohmann::json(nullptr);
    j["category_probability"] = finite_or_null(a.category_probability);
    j["track_category"] =
        a.track_category >= 0 ? nlohmann::json(category_name(a.track_category, cats)) : nlohmann::json(nullptr);
    j["track_id"] = a.track_id ? nlohmann::json(*a.track_id) : nlohmann::json(nullptr);
    j["last_track_id"] = a.last_track_id ? nlohmann::json(*a.last_track_id) : nlohmann::json(nullptr);
    j["created"] = a.created;
    j["last_seen"] = a.last_seen;
    j["last_updated"] = a.last_updated;
    j["from_fluent"] = a.from_fluent;
    anchors.push_back(std::move(j));
  }
  return nlohmann::json{{"categories", cats}, {"anchors", anchors}};
}

}  // namespace anchoring
