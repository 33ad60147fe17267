#include "anchoring/anchoring_system.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "anchoring/scene_features.hpp"
#include "pgm/inference.hpp"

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
  a.confidences = Eigen::Map<const Eigen::VectorXd>(d.confidences.data(), static_cast<Eigen::Index>(d.confidences.size()));
  a.last_seen = stamp;
  a.last_updated = stamp;
  a.removal_evidence = 0;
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

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

std::string to_string(TrackCategoryRule r) {
  return r == TrackCategoryRule::kMajorityVote ? "majority-vote" : "fused-probability";
}

TrackCategoryRule parse_track_category_rule(std::string_view name) {
  if (name == "majority-vote") return TrackCategoryRule::kMajorityVote;
  if (name == "fused-probability") return TrackCategoryRule::kFusedProbability;
  throw pgm::OptionsError("track category rule: expected \"majority-vote\" or \"fused-probability\", found \"" +
                          std::string(name) + "\"");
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
  if (!pgm::supports_map(inference)) {
    throw pgm::OptionsError("AnchoringOptions.inference: method " + pgm::to_string(inference) +
                            " does not compute a MAP assignment");
  }
}

std::string to_string(EventKind k) {
  switch (k) {
    case EventKind::kFind: return "find";
    case EventKind::kTrack: return "track";
    case EventKind::kLose: return "lose";
    case EventKind::kReacquire: return "reacquire";
    case EventKind::kDiscover: return "discover";
    case EventKind::kDestroy: return "destroy";
    case EventKind::kRelabel: return "relabel";
  }
  return "?";
}

AnchoringSystem::AnchoringSystem(const AnchoringModel& model, AnchoringOptions options,
                                 std::optional<CameraIntrinsics> camera)
    : model_(model),
      options_(std::move(options)),
      camera_(camera),
      removed_detector_(options_.removed_object),
      world_(model.categories) {
  options_.validate();
  scene_graph_options_.context_range = std::isnan(options_.context_range) ? model.context_range : options_.context_range;
  scene_graph_options_.validate();
  if (!model_.similarity.trained()) throw std::invalid_argument("anchoring system: the model has no trained similarity SVM");
  if (model_.similarity.num_categories() != world_.num_categories()) {
    throw std::invalid_argument("anchoring system: the similarity SVM was trained for " +
                                std::to_string(model_.similarity.num_categories()) + " categories, the model has " +
                                std::to_string(world_.num_categories()));
  }
  if (options_.joint_recognition) {
    if (model_.crf.num_node_types() < 1 || model_.crf.node_type(0).num_classes() != world_.num_categories() ||
        model_.crf.find_edge_type(kObjectEdgeType) != 0) {
      throw std::invalid_argument("anchoring system: the model's CRF does not have the scene schema (node type \"object\" "
                                  "over the categories, edge type \"object_object\")");
    }
    solver_ = pgm::make_map_solver(options_.inference, options_.inference_params);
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

  // 1. Track.
  std::vector<char> matched_anchor(static_cast<std::size_t>(world_.size()), 0);
  std::vector<int> new_detections;
  for (std::size_t i = 0; i < nd; ++i) {
    const Detection& d = frame.detections[i];
    int hit = -1;
    if (options_.use_track_ids && d.track_id) {
      for (int a = 0; a < world_.size() && hit < 0; ++a) {
        if (world_[a].tracked() && world_[a].track_id == d.track_id) hit = a;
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
    Event& e = event(EventKind::kTrack, a);
    e.detection = static_cast<int>(i);
    e.track_id = d.track_id;
  }
  // 2. Lose.
  for (int a = 0; a < world_.size(); ++a) {
    Anchor& an = world_[a];
    if (!an.tracked() || matched_anchor[static_cast<std::size_t>(a)]) continue;
    Event& e = event(EventKind::kLose, an);
    e.track_id = an.track_id;
    an.state = AnchorState::kUntracked;
    an.track_id.reset();
    an.last_updated = frame.stamp;
  }
  // 3. Reacquire / Discover (Algorithm 1).
  if (!new_detections.empty()) {
    std::vector<int> untracked;
    std::vector<Eigen::Vector3d> untracked_pos, object_pos;
    for (int a = 0; a < world_.size(); ++a) {
      if (!world_[a].tracked()) {
        untracked.push_back(a);
        untracked_pos.push_back(world_[a].position);
      }
    }
    for (int i : new_detections) object_pos.push_back(frame.detections[static_cast<std::size_t>(i)].box.center);
    const std::vector<int> gated = gate_anchors(object_pos, untracked_pos, options_.gating_radius);
    std::vector<int> candidates;
    for (int g : gated) candidates.push_back(untracked[static_cast<std::size_t>(g)]);
    Eigen::MatrixXd s(static_cast<Eigen::Index>(new_detections.size()), static_cast<Eigen::Index>(candidates.size()));
    for (std::size_t r = 0; r < new_detections.size(); ++r) {
      const Detection& d = frame.detections[static_cast<std::size_t>(new_detections[r])];
      const Eigen::Map<const Eigen::VectorXd> c(d.confidences.data(), k);
      const features::SimilarityObject x{d.box, c};
      for (std::size_t j = 0; j < candidates.size(); ++j) {
        const Anchor& an = world_[candidates[j]];
        s(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(j)) =
            model_.similarity.similarity(x, features::SimilarityObject{an.box, an.confidences});
      }
    }
    const AssociationResult assoc = associate(s, options_.association);
    // Ids of the candidates: indices shift once anchors are added.
    std::vector<AnchorId> candidate_ids;
    for (int c : candidates) candidate_ids.push_back(world_[c].id);
    for (std::size_t r = 0; r < new_detections.size(); ++r) {
      const auto di = static_cast<std::size_t>(new_detections[r]);
      const Detection& d = frame.detections[di];
      const int chosen = assoc.anchor_of_object[r];
      const int proposed = assoc.proposed_anchor_of_object[r];
      if (chosen >= 0) {
        Anchor& an = world_[candidates[static_cast<std::size_t>(chosen)]];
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
  // 4. Destroy (Algorithm 2) on every untracked anchor.
  if (options_.detect_removed && cloud != nullptr && camera_) {
    for (int a = 0; a < world_.size();) {
      if (world_[a].tracked()) {
        ++a;
        continue;
      }
      ++result.removal_checks;
      const RemovalResult r = removed_detector_.check(world_[a].box, frame.camera_pose, *camera_, *cloud,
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
  }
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
  // Detection index of each tracked anchor (for the per-detection output).
  auto distribution_out = [&](const Anchor& a, const Eigen::VectorXd& dist) {
    for (std::size_t i = 0; i < nd; ++i) {
      if (result.anchor_of_detection[i] == a.id) result.distribution_of_detection[i] = dist;
    }
  };

  if (!options_.joint_recognition) {
    for (int a = 0; a < world_.size(); ++a) {
      Anchor& an = world_[a];
      if (!an.tracked()) continue;
      const Eigen::VectorXd dist = normalised(an.confidences);
      const int label = argmax(dist);
      relabel(an, label, dist[label]);
      update_track_category(an, label, dist);
      distribution_out(an, dist);
    }
    return;
  }

  std::vector<Eigen::Vector3d> positions;
  std::vector<bool> tracked;
  positions.reserve(static_cast<std::size_t>(world_.size()));
  for (const Anchor& a : world_.anchors()) {
    positions.push_back(a.position);
    tracked.push_back(a.tracked());
  }
  const SceneGraph sg = build_scene_graph(positions, tracked, scene_graph_options_);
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
  SceneFeatureOptions feature_options;
  feature_options.context_range = scene_graph_options_.context_range;
  const features::Table table = table_.value_or(features::Table{});
  anchoring::build_scene_graph(table, node_boxes_, node_confidences_, feature_options, crf_graph_);
  const pgm::FactorGraph fg = pgm::instantiate(model_.crf, crf_graph_);
  const pgm::MapResult map = solver_->solve(fg);
  result.map_energy = map.energy;
  result.map_iterations = map.iterations;
  const std::vector<Eigen::VectorXd> dist = conditional_distributions(fg, map.assignment);
  for (int n = 0; n < sg.num_nodes(); ++n) {
    Anchor& a = world_[sg.anchor_of_node[static_cast<std::size_t>(n)]];
    const int label = map.assignment[static_cast<std::size_t>(n)];
    const Eigen::VectorXd& d = dist[static_cast<std::size_t>(n)];
    relabel(a, label, d[label]);
    if (a.tracked()) {
      update_track_category(a, label, d);
      distribution_out(a, d);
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
      for (int l = 0; l < k; ++l) score[l] += f.log_table()[static_cast<Eigen::Index>(base + static_cast<std::size_t>(l) * stride)];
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
      j["similarity"] = finite_or_null(e.similarity);
      j["proposed_anchor"] = e.proposed_anchor >= 0 ? nlohmann::json(e.proposed_anchor) : nlohmann::json(nullptr);
      j["candidates"] = e.candidates;
      break;
    case EventKind::kDestroy:
      j["points_inside"] = e.points_inside;
      j["threshold"] = e.removal_threshold;
      break;
    case EventKind::kRelabel:
      j["from"] = e.old_category >= 0 ? nlohmann::json(category_name(e.old_category, categories)) : nlohmann::json(nullptr);
      j["to"] = category_name(e.new_category, categories);
      j["probability"] = finite_or_null(e.probability);
      break;
    case EventKind::kFind:
      j["category"] = e.new_category >= 0 ? nlohmann::json(category_name(e.new_category, categories)) : nlohmann::json(nullptr);
      break;
    default:
      break;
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
    j["track_category"] = a.track_category >= 0 ? nlohmann::json(category_name(a.track_category, cats)) : nlohmann::json(nullptr);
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
