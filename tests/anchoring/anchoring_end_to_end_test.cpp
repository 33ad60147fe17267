// An end-to-end run on small simulated recordings with a known answer: train
// on some scenes, run the pipeline on another, and check that anchors match
// the true objects, removed objects are destroyed and context improves on
// the local recogniser.
#include <algorithm>
#include <filesystem>
#include <string>

#include <unistd.h>
#include <map>
#include <set>
#include <variant>

#include <gtest/gtest.h>

#include "anchoring/anchoring_system.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/simulator.hpp"
#include "anchoring/track_evaluation.hpp"
#include "anchoring/training.hpp"
#include "pgm/crf_pipeline.hpp"

namespace anchoring {
namespace {

// Scenes 1..kHeldOut are held out; the model is trained on the others.
constexpr int kHeldOut = 3;

SimulatorOptions small_dataset() {
  SimulatorOptions o;
  o.scenes = 13;
  o.seed = 11;
  o.min_stops = 3;
  o.max_stops = 4;
  o.dwell_time = 10.0;
  o.cloud_every = 2;
  o.removals = 1;
  return o;
}

class EndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::path(::testing::TempDir()) /
                                     ("anchoring_end_to_end_" + std::to_string(::getpid())));
    std::filesystem::remove_all(*dir_);
    try {
      simulate_dataset(small_dataset(), *dir_);
    } catch (const std::exception& e) {
      // A build without PCL cannot write the clouds.
      skip_reason_ = new std::string(e.what());
      return;
    }
    TrainingData data;
    std::vector<std::filesystem::path> training;
    for (int s = kHeldOut + 1; s <= small_dataset().scenes; ++s) {
      training.push_back(*dir_ / ((s < 10 ? "scene_0" : "scene_") + std::to_string(s)));
      RecordingReader reader(training.back());
      collect_training_data(reader, {}, data);
    }
    // The system's defaults: the log-confidence unary, default_crf_objective(), and the CRF's
    // training graphs as the defaults say.
    AnchoringTrainingOptions options;
    options.objective.num_threads = 1;
    options.trainer.max_evaluations = 400;
    const SimilarityModel svm = train_similarity_model(data, options);
    data.graphs = crf_training_graphs(data, svm, training, options, AnchoringOptions{});
    model_ = new AnchoringModel(train_anchoring_model(data, options));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete model_;
    delete skip_reason_;
  }

  void SetUp() override {
#ifdef CA_HAVE_PCL
    if (skip_reason_ != nullptr) FAIL() << "cannot simulate the recordings: " << *skip_reason_;
#else
    if (skip_reason_ != nullptr) GTEST_SKIP() << "cannot simulate the recordings: " << *skip_reason_;
#endif
  }

  struct Run {
    TrackEvaluationReport report;
    // truth object -> anchors its detections went to (with counts)
    std::map<std::string, std::map<AnchorId, int>> anchors_of_object;
    std::set<std::string> removed;
    std::set<AnchorId> destroyed;
    std::set<AnchorId> final_anchors;
  };

  static Run run(const AnchoringOptions& options, int scene = 1) {
    RecordingReader reader(*dir_ / ("scene_0" + std::to_string(scene)));
    AnchoringSystem sys(*model_, options, reader.header().camera);
    TrackEvaluator evaluator(model_->categories);
    Run out;
    while (auto item = reader.next()) {
      if (const auto* t = std::get_if<TruthLine>(&*item)) {
        out.removed.insert(t->removed.begin(), t->removed.end());
        continue;
      }
      if (const auto* f = std::get_if<FluentLine>(&*item)) {
        sys.find(*f);
        continue;
      }
      const Frame& frame = std::get<Frame>(*item);
      std::optional<features::OrganizedCloud> cloud;
      if (frame.cloud) cloud = reader.load_cloud(frame);
      const FrameResult r = sys.process(frame, cloud ? &*cloud : nullptr);
      evaluator.add(frame, r);
      for (std::size_t i = 0; i < frame.detections.size(); ++i) {
        const auto& truth = frame.detections[i].truth;
        if (truth && truth->object) ++out.anchors_of_object[*truth->object][r.anchor_of_detection[i]];
      }
      for (const auto& e : r.events)
        if (e.kind == EventKind::kDestroy) out.destroyed.insert(e.anchor);
    }
    for (const auto& a : sys.world().anchors()) out.final_anchors.insert(a.id);
    out.report = evaluator.report();
    return out;
  }

  // The training data of the scenes after the held-out ones, every fourth
  // frame (for the tests that train again).
  static TrainingData training_scenes_every_fourth_frame() {
    TrainingData data;
    for (int s = kHeldOut + 1; s <= small_dataset().scenes; ++s) {
      RecordingReader reader(*dir_ / ((s < 10 ? "scene_0" : "scene_") + std::to_string(s)));
      collect_training_data(reader, {.frame_stride = 4}, data);
    }
    return data;
  }

  // The anchor that received most of an object's detections.
  static AnchorId main_anchor(const std::map<AnchorId, int>& counts) {
    AnchorId best = -1;
    int n = -1;
    for (const auto& [a, c] : counts)
      if (c > n) best = a, n = c;
    return best;
  }

  static std::filesystem::path* dir_;
  static AnchoringModel* model_;
  static std::string* skip_reason_;
};

std::filesystem::path* EndToEnd::dir_ = nullptr;
AnchoringModel* EndToEnd::model_ = nullptr;
std::string* EndToEnd::skip_reason_ = nullptr;

TEST_F(EndToEnd, AnchorsMatchTheTrueObjects) {
  const Run r = run({});
  ASSERT_GT(r.anchors_of_object.size(), 3u);
  int detections = 0, on_main_anchor = 0;
  std::map<AnchorId, std::string> owner;
  for (const auto& [object, counts] : r.anchors_of_object) {
    const AnchorId main = main_anchor(counts);
    for (const auto& [a, c] : counts) {
      detections += c;
      if (a == main) on_main_anchor += c;
    }
    // No two objects share their main anchor.
    EXPECT_TRUE(owner.emplace(main, object).second) << object << " and " << owner[main];
  }
  EXPECT_GT(static_cast<double>(on_main_anchor) / detections, 0.9);
  EXPECT_LT(r.report.anchors_per_object_mean, 1.5);
}

TEST_F(EndToEnd, RemovedObjectsAreDestroyedAndPresentOnesKept) {
  const Run r = run({});
  ASSERT_FALSE(r.removed.empty());
  int removed_destroyed = 0, kept_destroyed = 0, kept = 0;
  for (const auto& [object, counts] : r.anchors_of_object) {
    const AnchorId main = main_anchor(counts);
    if (r.removed.count(object)) {
      removed_destroyed += r.destroyed.count(main) ? 1 : 0;
    } else {
      ++kept;
      kept_destroyed += r.destroyed.count(main) && !r.final_anchors.count(main) ? 1 : 0;
    }
  }
  EXPECT_GE(removed_destroyed, 1);
  // Localisation error makes Algorithm 2 destroy the odd present object
  // (docs/anchoring/pipeline.md, "Removed-object detection"); at most one here.
  EXPECT_LE(kept_destroyed, 1);
  EXPECT_GT(kept, 3);
}

// Over every held-out scene: one scene of some 25 tracks is too few to show
// a difference of a few tracks.
TEST_F(EndToEnd, ContextImprovesOnTheLocalRecogniser) {
  int tracks = 0, crf = 0, local = 0;
  for (int scene = 1; scene <= kHeldOut; ++scene) {
    const Run r = run({}, scene);
    tracks += r.report.tracks;
    crf += r.report.crf_vote.correct;
    local += r.report.local_vote.correct;
  }
  EXPECT_GT(tracks, 40);
  EXPECT_GT(crf, local) << tracks << " tracks";
  std::printf("%d tracks: CRF %d right, local %d\n", tracks, crf, local);
}

// By default the CRF's strengths are chosen by inner cross-validation over
// the training scenes only, over the whole grid with "no edges" (as `pgm
// train`'s), and the model records the choice; given as numbers with one
// unary mode, they are trained as given, with no selection.
TEST_F(EndToEnd, CrfStrengthsAreChosenInsideTheTrainingScenesByDefaultAndFixedWhenGiven) {
  EXPECT_EQ(std::string(pgm::kDefaultL2Strength), "auto");
  const AnchoringTrainingOptions defaults;
  ASSERT_TRUE(defaults.selection.has_value());
  EXPECT_EQ(defaults.selection->max_graphs, default_crf_selection().max_graphs);
  EXPECT_EQ(defaults.selection->rule, pgm::SelectionRule::kBest);
  ASSERT_TRUE(model_->crf_training && model_->crf_training->selection);
  const pgm::SelectionResult& sel = *model_->crf_training->selection;
  const pgm::SelectionCandidate* best = sel.best();
  ASSERT_NE(best, nullptr) << sel.note;
  EXPECT_EQ(sel.folds, std::min(5, small_dataset().scenes - kHeldOut));
  EXPECT_EQ(model_->crf_training->l2_node, best->l2_node);
  EXPECT_EQ(model_->crf_training->l2_edge, best->l2_edge);
  std::set<double> node_strengths, edge_strengths;
  for (const pgm::SelectionCandidate& c : sel.candidates) {
    node_strengths.insert(c.l2_node);
    edge_strengths.insert(c.l2_edge);
    EXPECT_LE(c.accuracy(), best->accuracy());
  }
  const pgm::HyperparameterGrid grid;
  EXPECT_EQ(node_strengths, std::set<double>(grid.l2_node.begin(), grid.l2_node.end()));
  std::set<double> edges(grid.l2_edge.begin(), grid.l2_edge.end());
  edges.insert(pgm::kNoEdges);
  EXPECT_EQ(edge_strengths, edges);

  const TrainingData data = training_scenes_every_fourth_frame();
  AnchoringTrainingOptions options;
  options.objective.num_threads = 1;
  options.trainer.max_evaluations = 100;
  options.unary_modes = {pgm::UnaryMode::kConfidenceFeatures};
  options.selection.reset();
  const AnchoringModel m = train_anchoring_model(data, options);
  ASSERT_TRUE(m.crf_training.has_value());
  EXPECT_FALSE(m.crf_training->selection.has_value());
  EXPECT_EQ(m.crf_training->l2_node, default_crf_objective().l2_node);
  EXPECT_EQ(m.crf_training->l2_edge, default_crf_objective().l2_edge);
}

// A choice of unary modes is made by the selection, each mode with its own
// local step, and the chosen mode is trained as if it had been given.
TEST_F(EndToEnd, AChoiceOfUnaryModesIsMadeInsideTheTrainingScenes) {
  const TrainingData data = training_scenes_every_fourth_frame();
  AnchoringTrainingOptions options;
  options.objective.num_threads = 1;
  options.trainer.max_evaluations = 100;
  options.selection.reset();
  EXPECT_EQ(options.unary_modes,
            (std::vector<pgm::UnaryMode>{pgm::UnaryMode::kConfidenceScaled, pgm::UnaryMode::kConfidenceFeatures}));
  // Without a selection, the choice is made on one-point grids of the
  // objective's strengths: as with that selection given.
  AnchoringTrainingOptions selected = options;
  selected.selection = default_crf_selection();
  selected.selection->num_threads = 1;
  selected.selection->grid.l2_node = {options.objective.l2_node};
  selected.selection->grid.l2_edge = {options.objective.l2_edge};
  selected.selection->grid.allow_no_edges = false;
  const pgm::SelectionOptions fixed = with_fixed_strengths(*selected.selection, 0.5, 2.0);
  EXPECT_EQ(fixed.grid.l2_node, std::vector<double>{0.5});
  EXPECT_EQ(fixed.grid.l2_edge, std::vector<double>{2.0});
  EXPECT_FALSE(fixed.grid.allow_no_edges);
  const pgm::SelectionOptions node_only = with_fixed_strengths(default_crf_selection(), 0.5, std::nullopt);
  EXPECT_EQ(node_only.grid.l2_node, std::vector<double>{0.5});
  EXPECT_EQ(node_only.grid.l2_edge, pgm::HyperparameterGrid{}.l2_edge);
  EXPECT_TRUE(node_only.grid.allow_no_edges);
  const AnchoringModel m = train_anchoring_model(data, options);
  const AnchoringModel with_selection = train_anchoring_model(data, selected);
  EXPECT_TRUE(std::ranges::equal(m.crf.parameters(), with_selection.crf.parameters()));
  ASSERT_TRUE(m.crf_training && m.crf_training->selection);
  const pgm::SelectionResult& sel = *m.crf_training->selection;
  std::vector<std::string> names;
  for (const pgm::SelectionCandidate& c : sel.candidates) names.push_back(c.variant);
  EXPECT_EQ(names, (std::vector<std::string>{"confidence_scaled:paper", "confidence_features:paper",
                                             "confidence_scaled:paper", "confidence_features:paper"}));
  const pgm::SelectionCandidate* best = sel.best();
  ASSERT_NE(best, nullptr) << sel.note;
  EXPECT_NE(best->l2_edge, pgm::kNoEdges);
  const pgm::UnaryMode chosen = best->variant == "confidence_features:paper" ? pgm::UnaryMode::kConfidenceFeatures
                                                                             : pgm::UnaryMode::kConfidenceScaled;
  EXPECT_EQ(m.crf.node_type(0).unary_mode, chosen);

  // Without confidences (the evaluation's CRF+A) the modes agree, and only
  // the first is trained.
  TrainingData no_confidences = data;
  for (pgm::LabelledCrfGraph& g : no_confidences.graphs)
    for (pgm::CrfNode& n : g.graph.nodes) n.confidence.clear();
  const AnchoringModel context_only = train_anchoring_model(no_confidences, options);
  ASSERT_TRUE(context_only.crf_training && context_only.crf_training->selection);
  names.clear();
  for (const pgm::SelectionCandidate& c : context_only.crf_training->selection->candidates) names.push_back(c.variant);
  EXPECT_EQ(names, (std::vector<std::string>{"", "confidence_scaled:paper"}));
  EXPECT_EQ(context_only.crf.node_type(0).unary_mode, pgm::UnaryMode::kConfidenceScaled);

  AnchoringTrainingOptions given = options;
  given.unary_modes = {chosen};
  given.selection.reset();
  const AnchoringModel direct = train_anchoring_model(data, given);
  const auto a = m.crf.parameters();
  const auto b = direct.crf.parameters();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-9) << "weight " << i;
}

TEST_F(EndToEnd, RunsWithoutTrackIds) {
  AnchoringOptions o;
  o.use_track_ids = false;
  const Run r = run(o);
  EXPECT_LT(r.report.anchors_per_object_mean, 2.0);
}

// Conditions the system was not tuned on (docs/anchoring/simulator.md): no
// clouds, 0.1 m localisation error per stop, a rotated round table far from
// the map origin, every object in view at every stop, the categories in a
// permuted order and the neutral truth rank. Trains on two tiny scenes and
// runs on a third.
TEST(EndToEndUnderOtherConditions, TrainsAndRunsOnRotatedRoundTablesWithPermutedCategoriesAndNoClouds) {
  SimulatorOptions o;
  o.scenes = 3;
  o.seed = 23;
  o.camera = CameraIntrinsics{80, 60, 65.625, 65.625, 39.5, 29.5, 0.5, 3.5};
  o.min_visible_pixels = 2;
  o.min_stops = 2;
  o.max_stops = 3;
  o.dwell_time = 6.0;
  o.cloud_every = 0;
  o.localization_error = 0.1;
  o.table_shape = TableShape::kRound;
  o.table_min_yaw = o.table_max_yaw = 1.1;
  o.table_placement = TablePlacement::kDistance;
  o.table_min_distance = o.table_max_distance = 15.0;
  o.whole_table_view = true;
  o.category_order = CategoryOrder::kPermuted;
  const auto dir =
      std::filesystem::path(::testing::TempDir()) / ("anchoring_end_to_end_other_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  simulate_dataset(o, dir);

  TrainingData data;
  for (const char* scene : {"scene_02", "scene_03"}) {
    RecordingReader reader(dir / scene);
    collect_training_data(reader, {}, data);
  }
  EXPECT_EQ(data.categories, simulated_categories(o));
  EXPECT_NE(data.categories, paper_categories());
  AnchoringTrainingOptions training;
  training.objective.num_threads = 1;
  training.trainer.max_evaluations = 200;
  const AnchoringModel model = train_anchoring_model(data, training);

  RecordingReader reader(dir / "scene_01");
  AnchoringSystem sys(model, {}, reader.header().camera);
  std::int64_t frames = 0, detections = 0, unassociated = 0;
  std::set<std::string> objects;
  std::map<std::string, std::set<AnchorId>> anchors_of_object;
  while (auto item = reader.next()) {
    const auto* frame = std::get_if<Frame>(&*item);
    if (!frame) continue;
    ++frames;
    const FrameResult r = sys.process(*frame, nullptr);
    ASSERT_EQ(r.anchor_of_detection.size(), frame->detections.size());
    for (std::size_t i = 0; i < frame->detections.size(); ++i) {
      ++detections;
      unassociated += r.anchor_of_detection[i] < 0;
      const auto& truth = frame->detections[i].truth;
      if (truth && truth->object) {
        objects.insert(*truth->object);
        anchors_of_object[*truth->object].insert(r.anchor_of_detection[i]);
      }
    }
  }
  EXPECT_GT(frames, 20);
  EXPECT_GT(detections, 100);
  EXPECT_EQ(unassociated, 0);  // every detection went to an anchor
  EXPECT_GE(sys.world().anchors().size(), objects.size() / 2);
  EXPECT_GT(objects.size(), 3u);
  std::size_t anchors = 0;
  for (const auto& [object, a] : anchors_of_object) anchors += a.size();
  EXPECT_LT(static_cast<double>(anchors) / objects.size(), 2.5);  // tracks of one object mostly share an anchor
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace anchoring
