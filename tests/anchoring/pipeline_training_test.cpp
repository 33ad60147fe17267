// Training on the scene graphs the pipeline itself builds (the world-model
// issue): ghosts are labelled by the majority truth object of their
// detections, artifacts are left out, and the run driver's observers see
// every line.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "anchoring/recording_reader.hpp"
#include "anchoring/recording_writer.hpp"
#include "anchoring/run_driver.hpp"
#include "anchoring/training.hpp"

namespace anchoring {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kCategories{"mug", "fork", "dish"};

AnchoringModel similarity_only_model() {
  AnchoringModel m;
  m.categories = kCategories;
  const double r = 1.0 / std::sqrt(2.0);
  m.similarity = SimilarityModel(features::SimilarityFeatureSet::kA, 3, {0.0, 0.0}, {1.0, 1.0}, {r, r}, -0.3 * r);
  m.context_range = 0.6;
  return m;
}

Detection det(std::int64_t track, double x, std::vector<double> conf, std::optional<std::string> object,
              std::optional<std::string> category) {
  Detection d;
  d.track_id = track;
  d.box.center = Eigen::Vector3d(x, 0.0, 0.8);
  d.box.size = Eigen::Vector3d(0.1, 0.1, 0.1);
  d.confidences = std::move(conf);
  d.truth = DetectionTruth{std::move(object), std::move(category)};
  return d;
}

fs::path write_recording(const std::string& name, const std::vector<Frame>& frames) {
  const fs::path dir = fs::temp_directory_path() / ("pipeline_training_" + name);
  fs::remove_all(dir);
  RecordingHeader h;
  h.scene = name;
  h.categories = kCategories;
  RecordingWriter w(dir, h);
  for (const auto& f : frames) w.write(f);
  w.close();
  return dir;
}

Frame frame(double stamp, std::vector<Detection> dets) {
  Frame f;
  f.stamp = stamp;
  f.detections = std::move(dets);
  return f;
}

TEST(PipelineTrainingGraphs, AGhostAnchorIsLabelledWithTheMajorityObjectOfItsDetections) {
  // A mug seen under track 1, then (after it was lost) under track 2 with an
  // association that never reacquires: the pipeline makes a second anchor
  // for the same mug. A dish and an artifact stand beside it.
  const std::vector<double> mug{0.2, 0.7, 0.1};  // the recogniser says fork
  const std::vector<double> dish{0.1, 0.1, 0.8};
  std::vector<Frame> frames;
  frames.push_back(frame(1.0, {det(1, 1.0, mug, "mug_a", "mug"), det(5, 1.3, dish, "dish_a", "dish"),
                               det(9, 1.15, dish, std::nullopt, std::nullopt)}));
  frames.push_back(frame(2.0, {det(5, 1.3, dish, "dish_a", "dish")}));
  frames.push_back(frame(3.0, {det(2, 1.2, mug, "mug_a", "mug"), det(5, 1.3, dish, "dish_a", "dish")}));
  const fs::path dir = write_recording("ghost", frames);

  AnchoringOptions o;
  o.lose_after_missed_frames = 1;
  o.reacquire_returning_track_ids = false;
  o.association.threshold = -10.0;
  o.merge.enabled = false;
  o.drift.enabled = false;
  TrainingDataOptions d;
  d.context_range = 0.6;
  RecordingReader reader(dir);
  std::vector<pgm::LabelledCrfGraph> graphs;
  collect_pipeline_graphs(reader, similarity_only_model(), o, d, graphs);
  ASSERT_EQ(graphs.size(), 3u);
  // Frame 1: mug, dish (the artifact's anchor is left out).
  EXPECT_EQ(graphs[0].labels, (std::vector<int>{0, 2}));
  EXPECT_EQ(graphs[0].group, "ghost");
  // Frame 3: the lost mug anchor, the dish and the ghost are all nodes, both
  // mug anchors labelled mug although the recogniser said fork.
  std::vector<int> labels = graphs[2].labels;
  std::sort(labels.begin(), labels.end());
  EXPECT_EQ(labels, (std::vector<int>{0, 0, 2}));
  EXPECT_EQ(graphs[2].graph.nodes.size(), 3u);
}

TEST(PipelineTrainingGraphs, TheChoiceOfGraphsIsHonoured) {
  const std::vector<double> mug{0.8, 0.1, 0.1};
  const fs::path dir = write_recording(
      "choice", {frame(1.0, {det(1, 1.0, mug, "m", "mug")}), frame(2.0, {det(1, 1.0, mug, "m", "mug")})});
  TrainingData data;
  data.categories = kCategories;
  pgm::LabelledCrfGraph perfect;
  perfect.labels = {1};
  perfect.group = "perfect";
  data.graphs = {perfect};
  AnchoringTrainingOptions t;
  t.data.context_range = 0.6;
  const AnchoringModel model = similarity_only_model();
  t.graphs = CrfTrainingGraphs::kPerfect;
  EXPECT_EQ(crf_training_graphs(data, model.similarity, {dir}, t, {}).size(), 1u);
  t.graphs = CrfTrainingGraphs::kPipeline;
  const auto pipeline = crf_training_graphs(data, model.similarity, {dir}, t, {});
  ASSERT_EQ(pipeline.size(), 2u);
  EXPECT_EQ(pipeline[0].group, "choice");
  t.graphs = CrfTrainingGraphs::kBoth;
  EXPECT_EQ(crf_training_graphs(data, model.similarity, {dir}, t, {}).size(), 3u);
  EXPECT_EQ(parse_crf_training_graphs("both"), CrfTrainingGraphs::kBoth);
  EXPECT_THROW(parse_crf_training_graphs("ghosts"), pgm::OptionsError);
}

TEST(RunDriver, ObserversSeeEveryLineInOrderAndTheEventLogCountsByKind) {
  const std::vector<double> mug{0.8, 0.1, 0.1};
  const fs::path dir = fs::temp_directory_path() / "pipeline_training_driver";
  fs::remove_all(dir);
  {
    RecordingHeader h;
    h.scene = "driver";
    h.categories = kCategories;
    RecordingWriter w(dir, h);
    FluentLine fl{0.5, "dish9", "dish", {}};
    fl.box.center = Eigen::Vector3d(3.0, 0.0, 0.8);
    fl.box.size = Eigen::Vector3d(0.2, 0.2, 0.05);
    w.write(fl);
    w.write(frame(1.0, {det(1, 1.0, mug, "m", "mug")}));
    w.write(TruthLine{1.5, {"m"}});
    w.write(frame(2.0, {}));
    w.close();
  }
  RecordingReader reader(dir);
  AnchoringOptions o;
  o.joint_recognition = false;
  const AnchoringModel model = similarity_only_model();
  AnchoringSystem system(model, o);
  std::ostringstream log_text;
  EventLogObserver log(log_text, kCategories);
  std::vector<std::string> seen;
  CallbackObserver order([&](std::int64_t i, const Frame&, const FrameResult&,
                             const AnchoringSystem&) { seen.push_back("frame" + std::to_string(i)); },
                         [&](const FluentLine& f, const std::vector<Event>&, const AnchoringSystem&) {
                           seen.push_back("fluent " + f.name);
                         },
                         [&](const TruthLine&, const AnchoringSystem&) { seen.push_back("truth"); });
  RunObserver* observers[] = {&log, &order};
  const RunStatistics s = run_recording(reader, system, observers);
  EXPECT_EQ(seen, (std::vector<std::string>{"fluent dish9", "frame0", "truth", "frame1"}));
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(s.detections, 1);
  EXPECT_EQ(log.count(EventKind::kFind), 1);
  EXPECT_EQ(log.count(EventKind::kDiscover), 1);
  long lines = 0;
  for (char c : log_text.str()) lines += c == '\n';
  long total = 0;
  for (auto k : kEventKinds) total += log.count(k);
  EXPECT_EQ(lines, total);
}

}  // namespace
}  // namespace anchoring
