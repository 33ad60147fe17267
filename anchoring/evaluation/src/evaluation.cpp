#include "anchoring/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <stdexcept>
#include <unordered_map>
#include <variant>

#include "anchoring/recording_reader.hpp"
#include "anchoring/run_driver.hpp"
#include "anchoring/scene_features.hpp"
#include "anchoring/scene_graph.hpp"
#include "anchoring/track_evaluation.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/inference.hpp"
#include "pgm/output_file.hpp"
#include "pgm/run_monitor.hpp"

namespace anchoring {
namespace {

constexpr std::array<features::SimilarityFeatureSet, 4> kTable4Sets = {
    features::SimilarityFeatureSet::kA, features::SimilarityFeatureSet::kB, features::SimilarityFeatureSet::kC,
    features::SimilarityFeatureSet::kD};

// Column indices of `set` within the kAll features.
std::vector<int> columns_of(features::SimilarityFeatureSet set, const std::vector<std::string>& categories) {
  const auto all = features::similarity_feature_names(features::SimilarityFeatureSet::kAll, categories);
  const auto names = features::similarity_feature_names(set, categories);
  std::vector<int> cols;
  for (const auto& n : names) {
    const auto it = std::find(all.begin(), all.end(), n);
    if (it == all.end()) throw std::logic_error("similarity feature " + n + " is not among all features");
    cols.push_back(static_cast<int>(it - all.begin()));
  }
  return cols;
}

std::vector<SimilaritySample> subset(const std::vector<SimilaritySample>& samples, const std::vector<int>& cols) {
  std::vector<SimilaritySample> out;
  out.reserve(samples.size());
  for (const auto& s : samples) {
    SimilaritySample t;
    t.same = s.same;
    t.group = s.group;
    t.features.reserve(cols.size());
    for (int c : cols) t.features.push_back(s.features[static_cast<std::size_t>(c)]);
    out.push_back(std::move(t));
  }
  return out;
}

ClassReport class_report(int tp, int fp, int fn) {
  ClassReport c;
  c.precision = tp + fp == 0 ? 0.0 : static_cast<double>(tp) / (tp + fp);
  c.recall = tp + fn == 0 ? 0.0 : static_cast<double>(tp) / (tp + fn);
  c.f1 = c.precision + c.recall == 0 ? 0.0 : 2 * c.precision * c.recall / (c.precision + c.recall);
  c.support = tp + fn;
  return c;
}

int argmax(const Eigen::VectorXd& v) {
  int best = 0;
  for (int i = 1; i < v.size(); ++i)
    if (v[i] > v[best]) best = i;
  return best;
}
int argmax_votes(const std::vector<int>& v) {
  int best = 0;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] > v[static_cast<std::size_t>(best)]) best = static_cast<int>(i);
  return best;
}

// Per-track votes of the four methods.
struct TrackVotes {
  int truth = -1;
  std::array<std::vector<int>, 4> votes;
};

nlohmann::json report_json(const BinaryReport& r) {
  auto cls = [](const ClassReport& c) {
    return nlohmann::json{{"precision", c.precision}, {"recall", c.recall}, {"f1", c.f1}, {"support", c.support}};
  };
  return {
      {"different", cls(r.different)}, {"same", cls(r.same)}, {"average", cls(r.average)}, {"accuracy", r.accuracy}};
}
nlohmann::json cell_json(const AccuracyCell& c) {
  return {{"correct", c.correct}, {"total", c.total}, {"accuracy", c.accuracy()}};
}

}  // namespace

void EvaluationOptions::validate() const {
  training.data.validate();
  training.similarity.validate();
  system.validate();
  if (max_scenes < 0) throw pgm::OptionsError("EvaluationOptions.max_scenes must be >= 0");
}

BinaryReport make_binary_report(int ss, int sd, int ds, int dd) {
  BinaryReport r;
  r.same = class_report(ss, ds, sd);
  r.different = class_report(dd, sd, ds);
  const int n = ss + sd + ds + dd;
  r.average.support = n;
  if (n > 0) {
    auto w = [&](double a, double b) { return (a * r.different.support + b * r.same.support) / n; };
    r.average.precision = w(r.different.precision, r.same.precision);
    r.average.recall = w(r.different.recall, r.same.recall);
    r.average.f1 = w(r.different.f1, r.same.f1);
    r.accuracy = static_cast<double>(ss + dd) / n;
  }
  return r;
}

std::vector<std::filesystem::path> list_recordings(const std::filesystem::path& dataset) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dataset, ec)) {
    if (e.is_directory() && std::filesystem::exists(e.path() / "recording.jsonl")) out.push_back(e.path());
  }
  if (ec) throw std::runtime_error(dataset.string() + ": cannot list the dataset (" + ec.message() + ")");
  std::sort(out.begin(), out.end());
  if (out.size() < 2) {
    throw std::runtime_error(
        dataset.string() +
        ": leave-one-scene-out needs at least two recordings (sub-directories with recording.jsonl)");
  }
  return out;
}

EvaluationResults run_evaluation(const std::filesystem::path& dataset, const EvaluationOptions& options,
                                 const EvaluationProgress& progress) {
  options.validate();
  const pgm::Stopwatch total_watch;
  auto say = [&](const std::string& m, int fold, int folds) {
    if (progress) progress(m, fold, folds);
  };
  auto recordings = list_recordings(dataset);
  if (options.max_scenes > 0 && static_cast<int>(recordings.size()) > options.max_scenes) {
    recordings.resize(static_cast<std::size_t>(options.max_scenes));
  }
  const int n = static_cast<int>(recordings.size());
  EvaluationResults res;

  // Training data of every scene, once (all similarity features; subsets later).
  std::vector<TrainingData> per_scene(static_cast<std::size_t>(n));
  TrainingDataOptions data_options = options.training.data;
  data_options.feature_set = features::SimilarityFeatureSet::kAll;
  for (int i = 0; i < n; ++i) {
    RecordingReader reader(recordings[static_cast<std::size_t>(i)], {.check_clouds = false});
    collect_training_data(reader, data_options, per_scene[static_cast<std::size_t>(i)]);
    std::string scene = reader.header().scene;
    if (scene.empty()) scene = recordings[static_cast<std::size_t>(i)].filename().string();
    if (scene.empty() || !scene_name_problem(scene).empty()) scene = "recording_" + std::to_string(i + 1);
    res.scenes.push_back(std::move(scene));
    say("collected training data of " + res.scenes.back(), 0, n);
  }
  res.categories = per_scene[0].categories;
  const auto& cats = res.categories;
  const int k = static_cast<int>(cats.size());
  for (int i = 1; i < n; ++i) {
    if (per_scene[static_cast<std::size_t>(i)].categories != cats) {
      throw std::runtime_error(recordings[static_cast<std::size_t>(i)].string() + ": categories differ from those of " +
                               recordings[0].string());
    }
  }
  const auto main_cols = columns_of(options.training.data.feature_set, cats);
  std::map<std::string, std::vector<int>> set_cols;
  for (auto s : kTable4Sets) set_cols[features::to_string(s)] = columns_of(s, cats);
  for (const auto& [name, cols] : set_cols) res.similarity_counts[name] = {0, 0, 0, 0};

  // Fig. 11: every set (a) pair and one SVM on all of them.
  {
    std::vector<SimilaritySample> all_a;
    for (const auto& d : per_scene) {
      auto s = subset(d.similarity, set_cols.at("a"));
      all_a.insert(all_a.end(), s.begin(), s.end());
    }
    for (const auto& s : all_a) res.similarity_samples.push_back({s.features[0], s.features[1], s.same ? 1.0 : 0.0});
    SimilarityTrainingOptions so = options.training.similarity;
    so.feature_set = features::SimilarityFeatureSet::kA;
    res.similarity_all = SimilarityModel::train(all_a, k, so);
  }

  std::vector<TrackVotes> all_tracks;
  res.confusion.assign(static_cast<std::size_t>(k), std::vector<int>(static_cast<std::size_t>(k), 0));
  double feature_time = 0, inference_time = 0, pipeline_time = 0;
  long graphs_timed = 0, frames_total = 0;
  // One event log per fold, named after its scene (validated by the reader
  // to be a plain file name); recordings of one scene get a numbered suffix.
  std::vector<std::string> event_log_names;
  for (int i = 0; i < n; ++i) {
    const std::string& scene = res.scenes[static_cast<std::size_t>(i)];
    std::string name = scene + ".jsonl";
    for (int copy = 2; std::find(event_log_names.begin(), event_log_names.end(), name) != event_log_names.end();
         ++copy) {
      name = scene + "-" + std::to_string(copy) + ".jsonl";
    }
    event_log_names.push_back(std::move(name));
  }
  if (!options.events_dir.empty()) {
    std::filesystem::create_directories(options.events_dir);
    pgm::remove_stale_temporaries(options.events_dir);
  }

  for (int fold = 0; fold < n; ++fold) {
    const std::string& scene = res.scenes[static_cast<std::size_t>(fold)];
    say("fold " + std::to_string(fold + 1) + "/" + std::to_string(n) + ": training without " + scene, fold + 1, n);
    // Training set of the fold.
    TrainingData train;
    train.categories = cats;
    std::vector<SimilaritySample> train_all;
    for (int j = 0; j < n; ++j) {
      if (j == fold) continue;
      const auto& d = per_scene[static_cast<std::size_t>(j)];
      train_all.insert(train_all.end(), d.similarity.begin(), d.similarity.end());
      train.graphs.insert(train.graphs.end(), d.graphs.begin(), d.graphs.end());
      train.recordings += d.recordings;
      train.frames += d.frames;
    }
    train.similarity = subset(train_all, main_cols);
    const pgm::Stopwatch train_watch;
    if (options.training.graphs != CrfTrainingGraphs::kPerfect) {
      // The CRF of the fold learns from the graphs the pipeline builds on the
      // fold's training scenes, with the fold's similarity SVM.
      std::vector<std::filesystem::path> train_recordings;
      for (int j = 0; j < n; ++j) {
        if (j != fold) train_recordings.push_back(recordings[static_cast<std::size_t>(j)]);
      }
      const SimilarityModel svm = train_similarity_model(train, options.training);
      train.graphs = crf_training_graphs(train, svm, train_recordings, options.training, options.system);
    }
    const AnchoringModel model = train_anchoring_model(train, options.training);
    res.timings.training_seconds.push_back(train_watch.seconds());
    // CRF+A: a CRF trained and run without local confidences (unary w_l . f).
    TrainingData train_context = train;
    for (auto& g : train_context.graphs)
      for (auto& node : g.graph.nodes) node.confidence.clear();
    const pgm::CrfModel context_crf = train_anchoring_crf(train_context, options.training).crf;

    // Table 4: one SVM per feature set on the other scenes, scored on this one.
    const auto& test_all = per_scene[static_cast<std::size_t>(fold)].similarity;
    for (const auto& [name, cols] : set_cols) {
      if (test_all.empty()) break;
      SimilarityTrainingOptions so = options.training.similarity;
      so.feature_set = features::parse_similarity_feature_set(name);
      const auto tr = subset(train_all, cols);
      const auto te = subset(test_all, cols);
      const SimilarityModel svm = SimilarityModel::train(tr, k, so);
      const SimilarityReport r = svm.evaluate(te);
      auto& c = res.similarity_counts[name];
      c[0] += r.same_correct;
      c[1] += r.same_total - r.same_correct;
      c[2] += r.different_total - r.different_correct;
      c[3] += r.different_correct;
    }

    // The pipeline on the left-out scene.
    say("fold " + std::to_string(fold + 1) + "/" + std::to_string(n) + ": running on " + scene, fold + 1, n);
    RecordingReader reader(recordings[static_cast<std::size_t>(fold)]);
    AnchoringSystem system(model, options.system, reader.header().camera);
    const auto solver = pgm::make_map_solver(options.system.inference);
    SceneFeatureOptions feature_options;
    feature_options.context_range = system.context_range();
    SceneGraphOptions sg_options;
    sg_options.context_range = system.context_range();
    std::optional<pgm::OutputFile> events_file;
    std::optional<EventLogObserver> event_log;
    if (!options.events_dir.empty()) {
      events_file.emplace(options.events_dir / event_log_names[static_cast<std::size_t>(fold)]);
      event_log.emplace(events_file->stream(), cats);
    }
    // Truth object of an anchor's last detection; empty for an artifact.
    std::unordered_map<AnchorId, std::optional<std::string>> object_of_anchor;
    // Every anchor's detections by truth object ("" for artifacts), over its life.
    std::unordered_map<AnchorId, std::map<std::string, int>> detections_of_anchor;
    std::set<TrackId> seen_track_ids;
    std::map<std::string, double> removed_at;  // truth: object -> stamp removed
    std::set<std::string> removed_with_anchor, removed_detected;
    std::vector<std::pair<std::string, double>> present_destroyed;  // object still there, stamp of its Destroy
    std::map<std::string, double> last_anchored;  // object -> last stamp a detection of it was anchored
    std::map<std::int64_t, TrackVotes> tracks;
    std::optional<features::Table> table;
    pgm::CrfGraph crf_graph;
    std::vector<features::OrientedBox> boxes;
    std::vector<Eigen::VectorXd> confidences;
    // MAP labels of `nodes` (anchor indices) over a scene graph with edges
    // within the context range; `local`: the system's CRF with the anchors'
    // confidences, otherwise the context-only CRF without confidences.
    auto crf_labels = [&](const std::vector<int>& nodes, bool local) {
      std::vector<int> labels;
      if (nodes.empty()) return labels;
      pgm::Stopwatch watch;
      boxes.clear();
      confidences.clear();
      for (int a : nodes) {
        boxes.push_back(system.world()[a].box);
        confidences.push_back(system.world()[a].confidences);
      }
      build_scene_graph(table.value_or(features::Table{}), boxes, confidences, feature_options, crf_graph);
      if (!local) {
        for (auto& node : crf_graph.nodes) node.confidence.clear();
      }
      const pgm::FactorGraph fg = pgm::instantiate(local ? model.crf : context_crf, crf_graph);
      feature_time += watch.seconds();
      watch.restart();
      const pgm::MapResult map = solver->solve(fg);
      inference_time += watch.seconds();
      ++graphs_timed;
      labels.assign(map.assignment.begin(), map.assignment.end());
      return labels;
    };
    auto on_truth = [&](const TruthLine& truth, const AnchoringSystem& sys) {
      for (const auto& o : truth.removed) {
        removed_at.emplace(o, truth.stamp);
        for (const auto& [id, obj] : object_of_anchor) {
          if (obj && *obj == o && sys.world().find_id(id) >= 0) removed_with_anchor.insert(o);
        }
      }
    };
    auto on_frame = [&](std::int64_t, const Frame& frame, const FrameResult& r, const AnchoringSystem& sys) {
      if (frame.table) table = frame.table;
      auto object_of_detection = [&](int d) -> std::optional<std::string> {
        if (d < 0 || d >= static_cast<int>(frame.detections.size())) return std::nullopt;
        const auto& t = frame.detections[static_cast<std::size_t>(d)].truth;
        if (!t || !t->object) return std::nullopt;
        return *t->object;
      };
      for (const auto& e : r.events) {
        if (e.kind == EventKind::kMerge) {
          ++res.world_model.merges;
          auto& into = detections_of_anchor[e.merged_into];
          for (const auto& [obj, count] : detections_of_anchor[e.anchor]) into[obj] += count;
          detections_of_anchor.erase(e.anchor);
          const auto it = object_of_anchor.find(e.anchor);
          if (it != object_of_anchor.end()) {
            const bool same = object_of_anchor.count(e.merged_into) && object_of_anchor[e.merged_into] == it->second;
            ++(same ? res.world_model.merges_right : res.world_model.merges_wrong);
          }
        }
        if (e.kind == EventKind::kReacquire || e.kind == EventKind::kDiscover) {
          // Tables 5/6 as the paper counts them: one decision per new track
          // id; a track id seen before is a returning track.
          const bool returning = e.track_id && seen_track_ids.count(*e.track_id) > 0;
          if (e.track_id) seen_track_ids.insert(*e.track_id);
          if (e.proposed_anchor >= 0) {
            const auto obj = object_of_detection(e.detection);
            const auto it = object_of_anchor.find(e.proposed_anchor);
            const bool same = obj && it != object_of_anchor.end() && it->second == obj;
            const bool associated = e.kind == EventKind::kReacquire;
            auto& d = returning ? res.returning_decisions : res.decisions;
            (same ? (associated ? d.same_associated : d.same_created)
                  : (associated ? d.different_associated : d.different_created))++;
          }
        }
        if (e.kind == EventKind::kDestroy) {
          ++res.removal.destroyed;
          const auto it = object_of_anchor.find(e.anchor);
          if (it != object_of_anchor.end() && !it->second) {
            ++res.removal.destroyed_artifact;
          } else if (it != object_of_anchor.end()) {
            const std::string& object = *it->second;
            const auto rm = removed_at.find(object);
            if (rm != removed_at.end() && rm->second <= e.stamp) {
              ++res.removal.destroyed_removed;
              removed_detected.insert(object);
            } else {
              present_destroyed.emplace_back(object, e.stamp);
            }
          }
        }
      }
      // Which anchor each detection went to, and its truth.
      for (std::size_t d = 0; d < frame.detections.size(); ++d) {
        if (d >= r.anchor_of_detection.size() || r.anchor_of_detection[d] < 0) continue;
        const AnchorId anchor = r.anchor_of_detection[d];
        const auto& truth = frame.detections[d].truth;
        if (!truth) continue;
        object_of_anchor[anchor] = truth->object;
        ++detections_of_anchor[anchor][truth->object.value_or("")];
        if (truth->object) last_anchored[*truth->object] = frame.stamp;
      }
      // Table 7 votes of this frame. Anchor index of each detection first.
      std::unordered_map<AnchorId, int> index_of;
      for (int a = 0; a < sys.world().size(); ++a) index_of[sys.world()[a].id] = a;
      std::vector<Eigen::Vector3d> positions;
      std::vector<bool> tracked;
      std::vector<int> tracked_nodes;
      for (int a = 0; a < sys.world().size(); ++a) {
        positions.push_back(sys.world()[a].position);
        tracked.push_back(sys.world()[a].tracked());
        if (sys.world()[a].tracked()) tracked_nodes.push_back(a);
      }
      const SceneGraph sg = build_scene_graph(positions, tracked, sg_options);
      std::vector<int> crf_a_label(static_cast<std::size_t>(sys.world().size()), -1);
      std::vector<int> crf_loc_label(crf_a_label.size(), -1);
      if (options.system.joint_recognition) {
        const auto la = crf_labels(sg.anchor_of_node, false);
        for (std::size_t i = 0; i < la.size(); ++i) crf_a_label[static_cast<std::size_t>(sg.anchor_of_node[i])] = la[i];
        const auto ll = crf_labels(tracked_nodes, true);
        for (std::size_t i = 0; i < ll.size(); ++i) crf_loc_label[static_cast<std::size_t>(tracked_nodes[i])] = ll[i];
      }
      for (std::size_t d = 0; d < frame.detections.size(); ++d) {
        const Detection& det = frame.detections[d];
        if (!det.track_id || !det.truth || !det.truth->category) continue;
        const auto cat_it = std::find(cats.begin(), cats.end(), *det.truth->category);
        if (cat_it == cats.end()) continue;
        TrackVotes& tv = tracks[*det.track_id];
        if (tv.truth < 0) {
          tv.truth = static_cast<int>(cat_it - cats.begin());
          for (auto& v : tv.votes) v.assign(static_cast<std::size_t>(k), 0);
        }
        const Eigen::Map<const Eigen::VectorXd> conf(det.confidences.data(),
                                                     static_cast<Eigen::Index>(det.confidences.size()));
        ++tv.votes[0][static_cast<std::size_t>(argmax(conf))];
        const AnchorId anchor = d < r.anchor_of_detection.size() ? r.anchor_of_detection[d] : -1;
        const auto ai = index_of.find(anchor);
        if (ai != index_of.end()) {
          const auto a = static_cast<std::size_t>(ai->second);
          if (crf_a_label[a] >= 0) ++tv.votes[1][static_cast<std::size_t>(crf_a_label[a])];
          if (crf_loc_label[a] >= 0) ++tv.votes[2][static_cast<std::size_t>(crf_loc_label[a])];
        }
        const int full = d < r.category_of_detection.size() ? r.category_of_detection[d] : -1;
        if (full >= 0 && full < k) ++tv.votes[3][static_cast<std::size_t>(full)];
      }
    };
    CallbackObserver scorer(on_frame, {}, on_truth);
    std::vector<RunObserver*> observers;
    if (event_log) observers.push_back(&*event_log);
    observers.push_back(&scorer);
    const RunStatistics run = run_recording(reader, system, observers);
    pipeline_time += run.pipeline_seconds;
    const long frames = run.frames;
    // World model: every anchor by the majority truth object of its detections.
    {
      std::map<std::string, int> anchors_of_object;
      for (const auto& [id, counts] : detections_of_anchor) {
        const auto best = std::max_element(counts.begin(), counts.end(),
                                           [](const auto& x, const auto& y) { return x.second < y.second; });
        if (best == counts.end()) continue;
        if (best->first.empty()) {
          ++res.world_model.artifact_anchors;
        } else {
          ++anchors_of_object[best->first];
        }
      }
      for (const auto& [obj, count] : anchors_of_object) {
        ++res.world_model.objects;
        res.world_model.object_anchors += count;
        res.world_model.duplicates += count - 1;
      }
    }
    for (const auto& [object, stamp] : present_destroyed) {
      const auto it = last_anchored.find(object);
      if (it != last_anchored.end() && it->second > stamp) ++res.removal.destroyed_present_reanchored;
    }
    res.removal.removed += static_cast<int>(removed_with_anchor.size());
    for (const auto& o : removed_with_anchor) res.removal.removed_detected += removed_detected.count(o) ? 1 : 0;
    if (events_file) events_file->commit();
    frames_total += frames;
    FoldResult fr;
    fr.scene = scene;
    fr.frames = frames;
    if (model.crf_training) {
      fr.crf_l2_node = model.crf_training->l2_node;
      fr.crf_l2_edge = model.crf_training->l2_edge;
      if (const auto* best = model.crf_training->selection ? model.crf_training->selection->best() : nullptr)
        fr.crf_variant = best->variant;
    }
    for (auto& [id, tv] : tracks) {
      ++fr.tracks;
      const bool full_ok = argmax_votes(tv.votes[3]) == tv.truth;
      fr.full_system.total++;
      fr.full_system.correct += full_ok ? 1 : 0;
      fr.local.total++;
      fr.local.correct += argmax_votes(tv.votes[0]) == tv.truth ? 1 : 0;
      all_tracks.push_back(std::move(tv));
    }
    res.folds.push_back(fr);
    say("fold " + std::to_string(fold + 1) + "/" + std::to_string(n) + ": " + scene + " done, " +
            std::to_string(fr.tracks) + " tracks, CRF+A+Loc " + std::to_string(fr.full_system.correct) + "/" +
            std::to_string(fr.full_system.total),
        fold + 1, n);
  }

  // Table 7 and Fig. 12.
  for (const auto& m : kTable7Methods) res.accuracy[m] = MethodAccuracy{};
  for (const auto& tv : all_tracks) {
    const bool small = is_small_category(cats[static_cast<std::size_t>(tv.truth)]);
    for (std::size_t m = 0; m < kTable7Methods.size(); ++m) {
      const bool voted = std::any_of(tv.votes[m].begin(), tv.votes[m].end(), [](int v) { return v > 0; });
      const bool ok = voted && argmax_votes(tv.votes[m]) == tv.truth;
      MethodAccuracy& acc = res.accuracy[kTable7Methods[m]];
      AccuracyCell& part = small ? acc.small : acc.others;
      part.total++;
      acc.total.total++;
      part.correct += ok ? 1 : 0;
      acc.total.correct += ok ? 1 : 0;
    }
    const bool voted = std::any_of(tv.votes[3].begin(), tv.votes[3].end(), [](int v) { return v > 0; });
    if (voted) ++res.confusion[static_cast<std::size_t>(tv.truth)][static_cast<std::size_t>(argmax_votes(tv.votes[3]))];
  }
  for (const auto& [name, c] : res.similarity_counts) res.similarity[name] = make_binary_report(c[0], c[1], c[2], c[3]);
  const auto& d = res.decisions;
  res.association = make_binary_report(d.same_associated, d.same_created, d.different_associated, d.different_created);
  const auto& rd = res.returning_decisions;
  res.returning_association =
      make_binary_report(rd.same_associated, rd.same_created, rd.different_associated, rd.different_created);
  res.timings.scene_graphs = graphs_timed;
  res.timings.frames = frames_total;
  res.timings.feature_extraction_seconds = graphs_timed ? feature_time / graphs_timed : 0.0;
  res.timings.inference_seconds = graphs_timed ? inference_time / graphs_timed : 0.0;
  res.timings.frame_pipeline_seconds = frames_total ? pipeline_time / frames_total : 0.0;
  res.timings.total_seconds = total_watch.seconds();
  return res;
}

nlohmann::json to_json(const EvaluationResults& r) {
  nlohmann::json j;
  j["format"] = "anchoring-evaluation";
  j["version"] = 1;
  j["categories"] = r.categories;
  j["scenes"] = r.scenes;
  nlohmann::json t4;
  for (const auto& [name, rep] : r.similarity) {
    t4[name] = report_json(rep);
    const auto& c = r.similarity_counts.at(name);
    t4[name]["counts"] = {{"same_as_same", c[0]},
                          {"same_as_different", c[1]},
                          {"different_as_same", c[2]},
                          {"different_as_different", c[3]}};
  }
  j["table4_similarity"] = t4;
  auto decisions_json = [](const AssociationDecisions& d) {
    return nlohmann::json{
        {"different_object", {{"created_new", d.different_created}, {"associated", d.different_associated}}},
        {"same_object", {{"created_new", d.same_created}, {"associated", d.same_associated}}},
        {"total", d.total()},
        {"accuracy", d.total() ? static_cast<double>(d.different_created + d.same_associated) / d.total() : 0.0}};
  };
  j["table5_decisions"] = decisions_json(r.decisions);
  j["table6_association"] = report_json(r.association);
  j["returning_track_ids"] = {{"decisions", decisions_json(r.returning_decisions)},
                              {"association", report_json(r.returning_association)}};
  const auto& w = r.world_model;
  j["world_model"] = {{"anchors_per_object", w.anchors_per_object()},
                      {"objects", w.objects},
                      {"object_anchors", w.object_anchors},
                      {"duplicates", w.duplicates},
                      {"artifact_anchors", w.artifact_anchors},
                      {"merges", w.merges},
                      {"merges_right", w.merges_right},
                      {"merges_wrong", w.merges_wrong}};
  nlohmann::json t7;
  for (const auto& [name, acc] : r.accuracy) {
    t7[name] = {{"small", cell_json(acc.small)}, {"others", cell_json(acc.others)}, {"total", cell_json(acc.total)}};
  }
  j["table7_accuracy"] = t7;
  j["fig12_confusion"] = {{"rows", "truth"}, {"columns", "CRF+A+Loc"}, {"matrix", r.confusion}};
  nlohmann::json samples = nlohmann::json::array();
  for (const auto& s : r.similarity_samples) samples.push_back({s[0], s[1], static_cast<int>(s[2])});
  j["fig11_similarity"] = {{"features", {"distance", "diff_object_types_norm", "same"}},
                           {"samples", samples},
                           {"svm", r.similarity_all.trained() ? r.similarity_all.to_json() : nlohmann::json(nullptr)}};
  j["removed_objects"] = {{"destroyed", r.removal.destroyed},
                          {"destroyed_removed", r.removal.destroyed_removed},
                          {"destroyed_artifact", r.removal.destroyed_artifact},
                          {"destroyed_present", r.removal.destroyed_present()},
                          {"destroyed_present_reanchored", r.removal.destroyed_present_reanchored},
                          {"removed", r.removal.removed},
                          {"removed_detected", r.removal.removed_detected},
                          {"precision", r.removal.precision()},
                          {"recall", r.removal.recall()}};
  const auto& t = r.timings;
  double train_mean = 0;
  for (double s : t.training_seconds) train_mean += s / std::max<std::size_t>(1, t.training_seconds.size());
  j["timings"] = {{"training_seconds_per_fold", t.training_seconds},
                  {"training_seconds_mean", train_mean},
                  {"feature_extraction_seconds_per_scene_graph", t.feature_extraction_seconds},
                  {"inference_seconds_per_scene_graph", t.inference_seconds},
                  {"frame_pipeline_seconds_per_frame", t.frame_pipeline_seconds},
                  {"scene_graphs_timed", t.scene_graphs},
                  {"frames", t.frames},
                  {"total_seconds", t.total_seconds}};
  nlohmann::json folds = nlohmann::json::array();
  for (const auto& f : r.folds) {
    const auto strength = [](double v) { return v == pgm::kNoEdges ? nlohmann::json("no edges") : nlohmann::json(v); };
    folds.push_back({{"scene", f.scene},
                     {"frames", f.frames},
                     {"tracks", f.tracks},
                     {"crf_a_loc", cell_json(f.full_system)},
                     {"loc", cell_json(f.local)},
                     {"crf_l2_node", strength(f.crf_l2_node)},
                     {"crf_l2_edge", strength(f.crf_l2_edge)},
                     {"crf_variant", f.crf_variant}});
  }
  j["folds"] = folds;
  return j;
}

}  // namespace anchoring
