#include "anchoring/training.hpp"

#include <algorithm>
#include <map>
#include <unordered_map>
#include <optional>
#include <variant>

#include "anchoring/data_association.hpp"
#include "anchoring/run_driver.hpp"
#include "anchoring/scene_features.hpp"
#include "anchoring/scene_graph.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/inference.hpp"

namespace anchoring {
namespace {

// An anchor of the perfect-association run.
struct OracleAnchor {
  std::optional<std::string> object;  // truth identity; empty for artifacts
  int category = -1;                  // truth category index
  features::OrientedBox box;
  Eigen::VectorXd confidences;
  std::optional<std::int64_t> track_id;
  bool tracked = false;
};

}  // namespace

void TrainingDataOptions::validate() const {
  if (!(gating_radius > 0.0)) throw pgm::OptionsError("TrainingDataOptions.gating_radius must be > 0 (metres)");
  if (!(context_range >= 0.0) || !std::isfinite(context_range)) {
    throw pgm::OptionsError("TrainingDataOptions.context_range must be finite and >= 0 (metres)");
  }
  if (frame_stride < 1) throw pgm::OptionsError("TrainingDataOptions.frame_stride must be >= 1");
}

void collect_training_data(RecordingReader& reader, const TrainingDataOptions& options, TrainingData& out) {
  options.validate();
  const RecordingHeader& header = reader.header();
  if (out.recordings == 0 && out.categories.empty()) {
    out.categories = header.categories;
  } else if (out.categories != header.categories) {
    throw RecordingError(reader.file(), 1, "categories differ from those of the first training recording");
  }
  const auto& cats = out.categories;
  const int k = static_cast<int>(cats.size());
  const int nf = features::similarity_feature_count(options.feature_set, k);
  std::vector<OracleAnchor> anchors;
  std::optional<features::Table> table;
  long frame_index = 0;
  SceneGraphOptions sg_options;
  sg_options.context_range = options.context_range;
  SceneFeatureOptions feature_options;
  feature_options.context_range = options.context_range;
  std::vector<features::OrientedBox> boxes;
  std::vector<Eigen::VectorXd> confidences;

  while (auto item = reader.next()) {
    if (const auto* truth = std::get_if<TruthLine>(&*item)) {
      // Perfect removal: the anchors of removed objects go away.
      std::erase_if(anchors, [&](const OracleAnchor& a) {
        return a.object && std::find(truth->removed.begin(), truth->removed.end(), *a.object) != truth->removed.end();
      });
      continue;
    }
    const auto* frame = std::get_if<Frame>(&*item);
    if (frame == nullptr) continue;  // fluents carry no ground truth identity
    if (frame->table) table = frame->table;
    ++out.frames;
    std::vector<char> seen(anchors.size(), 0);
    std::vector<std::size_t> fresh;
    for (std::size_t i = 0; i < frame->detections.size(); ++i) {
      const Detection& d = frame->detections[i];
      if (!d.truth) {
        throw RecordingError(reader.file(), reader.line_number(),
                             "detection " + std::to_string(i) + " has no \"truth\": training needs ground truth");
      }
      bool tracked = false;
      if (d.track_id) {
        for (std::size_t a = 0; a < anchors.size() && !tracked; ++a) {
          if (anchors[a].tracked && anchors[a].track_id == d.track_id) {
            anchors[a].box = d.box;
            anchors[a].confidences = Eigen::Map<const Eigen::VectorXd>(d.confidences.data(), k);
            seen[a] = 1;
            tracked = true;
          }
        }
      }
      if (!tracked) fresh.push_back(i);
    }
    for (std::size_t a = 0; a < anchors.size(); ++a) {
      if (!seen[a]) {
        anchors[a].tracked = false;
        anchors[a].track_id.reset();
      }
    }
    if (!fresh.empty()) {
      std::vector<std::size_t> untracked;
      std::vector<Eigen::Vector3d> untracked_pos, object_pos;
      for (std::size_t a = 0; a < anchors.size(); ++a) {
        if (!anchors[a].tracked) {
          untracked.push_back(a);
          untracked_pos.push_back(anchors[a].box.center);
        }
      }
      for (std::size_t i : fresh) object_pos.push_back(frame->detections[i].box.center);
      const std::vector<int> gated = gate_anchors(object_pos, untracked_pos, options.gating_radius);
      std::vector<char> taken(anchors.size(), 0);
      for (std::size_t i : fresh) {
        const Detection& d = frame->detections[i];
        const Eigen::Map<const Eigen::VectorXd> c(d.confidences.data(), k);
        const features::SimilarityObject x{d.box, c};
        for (int g : gated) {
          const OracleAnchor& a = anchors[untracked[static_cast<std::size_t>(g)]];
          SimilaritySample s;
          s.features.resize(static_cast<std::size_t>(nf));
          features::similarity_features(options.feature_set, x, features::SimilarityObject{a.box, a.confidences},
                                        s.features);
          s.same = d.truth->object && a.object && *d.truth->object == *a.object;
          s.group = header.scene;
          out.similarity.push_back(std::move(s));
        }
        // Ground-truth association: the untracked anchor of the same object.
        std::size_t target = anchors.size();
        if (d.truth->object) {
          for (std::size_t a : untracked) {
            if (!taken[a] && anchors[a].object == d.truth->object) target = a;
          }
        }
        OracleAnchor fresh_anchor;
        OracleAnchor& a = target < anchors.size() ? anchors[target] : fresh_anchor;
        a.object = d.truth->object;
        if (d.truth->category) {
          a.category = static_cast<int>(std::find(cats.begin(), cats.end(), *d.truth->category) - cats.begin());
          if (a.category >= k) {
            throw RecordingError(reader.file(), reader.line_number(),
                                 "truth category \"" + *d.truth->category + "\" is not a header category");
          }
        }
        a.box = d.box;
        a.confidences = c;
        a.track_id = d.track_id;
        a.tracked = true;
        if (target < anchors.size()) {
          taken[target] = 1;
        } else {
          anchors.push_back(std::move(fresh_anchor));
          taken.push_back(1);
        }
      }
    }
    // The scene graph of this frame, artifacts left out.
    if ((frame_index++ % options.frame_stride) != 0) continue;
    std::vector<Eigen::Vector3d> positions;
    std::vector<bool> tracked;
    for (const auto& a : anchors) {
      positions.push_back(a.box.center);
      tracked.push_back(a.tracked);
    }
    const SceneGraph sg = build_scene_graph(positions, tracked, sg_options);
    pgm::LabelledCrfGraph lg;
    boxes.clear();
    confidences.clear();
    for (int node : sg.anchor_of_node) {
      const OracleAnchor& a = anchors[static_cast<std::size_t>(node)];
      if (!a.object || a.category < 0) continue;
      boxes.push_back(a.box);
      confidences.push_back(a.confidences);
      lg.labels.push_back(a.category);
    }
    if (boxes.empty()) continue;
    build_scene_graph(table.value_or(features::Table{}), boxes, confidences, feature_options, lg.graph);
    lg.group = header.scene;
    out.graphs.push_back(std::move(lg));
  }
  ++out.recordings;
}

namespace {

constexpr pgm::EnumName<CrfTrainingGraphs> kCrfTrainingGraphsNames[] = {{CrfTrainingGraphs::kPipeline, "pipeline"},
                                                                        {CrfTrainingGraphs::kPerfect, "perfect"},
                                                                        {CrfTrainingGraphs::kBoth, "both"}};

}  // namespace

std::string to_string(CrfTrainingGraphs g) { return std::string(pgm::name_of(kCrfTrainingGraphsNames, g)); }

CrfTrainingGraphs parse_crf_training_graphs(std::string_view name) {
  return pgm::parse_name<pgm::OptionsError>(kCrfTrainingGraphsNames, name, "CRF training graphs",
                                            pgm::kExpectedFoundMessage);
}

void collect_pipeline_graphs(RecordingReader& reader, const AnchoringModel& model,
                             const AnchoringOptions& system_options, const TrainingDataOptions& options,
                             std::vector<pgm::LabelledCrfGraph>& out) {
  options.validate();
  AnchoringOptions so = system_options;
  so.joint_recognition = false;
  AnchoringSystem system(model, so, reader.header().camera);
  const auto& cats = model.categories;
  const int k = static_cast<int>(cats.size());
  const std::string group = reader.header().scene;
  // Every anchor's detections by truth object ("" for artifacts), and each
  // object's category.
  std::unordered_map<AnchorId, std::map<std::string, int>> detections_of;
  std::map<std::string, int> category_of;
  SceneGraphOptions sg_options;
  sg_options.context_range = options.context_range;
  SceneFeatureOptions feature_options;
  feature_options.context_range = options.context_range;
  std::optional<features::Table> table;
  std::vector<features::OrientedBox> boxes;
  std::vector<Eigen::VectorXd> confidences;
  CallbackObserver collect(
      [&](std::int64_t index, const Frame& frame, const FrameResult& r, const AnchoringSystem& sys) {
        if (frame.table) table = frame.table;
        for (const auto& e : r.events) {
          if (e.kind != EventKind::kMerge) continue;
          auto& into = detections_of[e.merged_into];
          for (const auto& [obj, n] : detections_of[e.anchor]) into[obj] += n;
          detections_of.erase(e.anchor);
        }
        for (std::size_t d = 0; d < frame.detections.size(); ++d) {
          const Detection& det = frame.detections[d];
          if (!det.truth) {
            throw RecordingError(reader.file(), reader.line_number(),
                                 "detection " + std::to_string(d) + " has no \"truth\": training needs ground truth");
          }
          if (d >= r.anchor_of_detection.size() || r.anchor_of_detection[d] < 0) continue;
          const std::string object = det.truth->object.value_or("");
          ++detections_of[r.anchor_of_detection[d]][object];
          if (!object.empty() && det.truth->category) {
            const auto it = std::find(cats.begin(), cats.end(), *det.truth->category);
            if (it == cats.end()) {
              throw RecordingError(reader.file(), reader.line_number(),
                                   "truth category \"" + *det.truth->category + "\" is not a header category");
            }
            category_of[object] = static_cast<int>(it - cats.begin());
          }
        }
        if (index % options.frame_stride != 0) return;
        const WorldModel& world = sys.world();
        std::vector<Eigen::Vector3d> positions;
        std::vector<bool> tracked;
        for (const Anchor& a : world.anchors()) {
          positions.push_back(a.position);
          tracked.push_back(a.tracked());
        }
        const SceneGraph sg = build_scene_graph(positions, tracked, sg_options);
        pgm::LabelledCrfGraph lg;
        boxes.clear();
        confidences.clear();
        for (int node : sg.anchor_of_node) {
          const Anchor& a = world[node];
          const auto it = detections_of.find(a.id);
          if (it == detections_of.end() || it->second.empty()) continue;
          const auto best = std::max_element(it->second.begin(), it->second.end(),
                                             [](const auto& x, const auto& y) { return x.second < y.second; });
          if (best->first.empty()) continue;  // an artifact's anchor
          const auto c = category_of.find(best->first);
          if (c == category_of.end() || c->second < 0 || c->second >= k) continue;
          boxes.push_back(a.box);
          confidences.push_back(a.confidences);
          lg.labels.push_back(c->second);
        }
        if (boxes.empty()) return;
        build_scene_graph(table.value_or(features::Table{}), boxes, confidences, feature_options, lg.graph);
        lg.group = group;
        out.push_back(std::move(lg));
      });
  RunObserver* observers[] = {&collect};
  RunDriverOptions driver;
  driver.load_clouds = so.detect_removed;
  run_recording(reader, system, observers, driver);
}

SimilarityModel train_similarity_model(const TrainingData& data, const AnchoringTrainingOptions& options) {
  SimilarityTrainingOptions sim = options.similarity;
  sim.feature_set = options.data.feature_set;
  return SimilarityModel::train(data.similarity, static_cast<int>(data.categories.size()), sim);
}

std::vector<pgm::LabelledCrfGraph> crf_training_graphs(const TrainingData& data, const SimilarityModel& similarity,
                                                       const std::vector<std::filesystem::path>& recordings,
                                                       const AnchoringTrainingOptions& options,
                                                       const AnchoringOptions& system_options) {
  std::vector<pgm::LabelledCrfGraph> graphs;
  if (options.graphs != CrfTrainingGraphs::kPipeline) graphs = data.graphs;
  if (options.graphs == CrfTrainingGraphs::kPerfect) return graphs;
  AnchoringModel model;
  model.categories = data.categories;
  model.context_range = options.data.context_range;
  model.gating_radius = options.data.gating_radius;
  model.similarity = similarity;
  for (const auto& r : recordings) {
    RecordingReader reader(r, {.check_clouds = false});
    if (reader.header().categories != data.categories) {
      throw RecordingError(reader.file(), 1, "categories differ from those of the first training recording");
    }
    collect_pipeline_graphs(reader, model, system_options, options.data, graphs);
  }
  return graphs;
}

pgm::ObjectiveOptions default_crf_objective() {
  pgm::ObjectiveOptions o;
  o.l2_node = 1e-3;
  o.l2_edge = 1.0;
  return o;
}

pgm::SelectionOptions default_crf_selection() {
  pgm::SelectionOptions o;
  o.max_graphs = 500;
  // prefer-default keeps the fixed strengths of the flags' default.
  o.default_strengths = {default_crf_objective().l2_node, default_crf_objective().l2_edge};
  return o;
}

pgm::SelectionOptions with_fixed_strengths(pgm::SelectionOptions base, std::optional<double> l2_node,
                                           std::optional<double> l2_edge) {
  if (l2_node) base.grid.l2_node = {*l2_node};
  if (l2_edge) {
    base.grid.l2_edge = {*l2_edge};
    base.grid.allow_no_edges = false;
  }
  return base;
}

AnchoringModel train_anchoring_model(const TrainingData& data, const AnchoringTrainingOptions& options) {
  AnchoringModel m = train_anchoring_crf(data, options);
  m.similarity = train_similarity_model(data, options);
  return m;
}

AnchoringModel train_anchoring_crf(const TrainingData& data, const AnchoringTrainingOptions& options) {
  if (data.categories.empty()) throw std::invalid_argument("training: no categories (no recording read)");
  if (data.graphs.empty())
    throw std::invalid_argument("training: the recordings gave no scene graph with a true object");
  AnchoringModel m;
  m.categories = data.categories;
  m.context_range = options.data.context_range;
  m.gating_radius = options.data.gating_radius;
  if (options.sharing.empty()) throw std::invalid_argument("training: no CRF sharing given");
  if (options.unary_modes.empty()) throw std::invalid_argument("training: no CRF unary mode given");
  std::optional<pgm::SelectionOptions> selection = options.selection;
  if (options.unary_modes.size() > 1 && !selection) {
    // The choice of unary mode alone, at the objective's strengths.
    selection = with_fixed_strengths(default_crf_selection(), options.objective.l2_node, options.objective.l2_edge);
    selection->num_threads = options.objective.num_threads;
  }
  m.crf = make_crf_model(data.categories, options.unary_modes.front(), options.sharing.front());
  if (selection) {
    // Each unary mode with each sharing; a variant is named by its sharing,
    // prefixed by its unary mode when there is a choice of modes.
    // Graphs without confidences (CRF+A) need one unary mode: the modes agree there.
    std::vector<pgm::ModelVariant> variants;
    for (pgm::UnaryMode mode : pgm::unary_modes_to_compare(options.unary_modes, data.graphs))
      for (CrfSharing s : options.sharing)
        variants.push_back({options.unary_modes.size() > 1 ? pgm::to_string(mode) + ":" + to_string(s) : to_string(s),
                            make_crf_model(data.categories, mode, s)});
    const auto solver = pgm::make_map_solver(options.selection_method);
    pgm::SelectedModel fitted =
        pgm::train_selected(variants, data.graphs, options.objective, options.trainer, *solver, *selection);
    m.crf = std::move(fitted.model);
    m.crf_training = std::move(fitted.training);
  } else {
    m.crf_training = pgm::train(m.crf, data.graphs, options.objective, options.trainer, true);
  }
  return m;
}

}  // namespace anchoring
