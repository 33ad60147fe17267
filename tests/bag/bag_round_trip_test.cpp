// A simulated recording through export_bag and import_bag comes back equal
// (floats within 1e-9, the same clouds), and the anchoring system gives the
// same events on both.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <unistd.h>

#include "anchoring/anchoring_model.hpp"
#include "anchoring/bag/bag_export.hpp"
#include "anchoring/bag/bag_import.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/run_driver.hpp"
#include "anchoring/simulator.hpp"
#include "anchoring/training.hpp"

namespace anchoring {
namespace {

constexpr double kTolerance = 1e-9;

SimulatorOptions small_scene() {
  SimulatorOptions o;
  o.scenes = 1;
  o.seed = 7;
  o.min_stops = 2;
  o.max_stops = 2;
  o.dwell_time = 8.0;
  o.cloud_every = 3;
  o.removals = 1;
  o.fluents = 2;
  return o;
}

void expect_box_near(const features::OrientedBox& a, const features::OrientedBox& b, const std::string& what) {
  EXPECT_LT((a.center - b.center).norm(), kTolerance) << what;
  EXPECT_LT((a.size - b.size).norm(), kTolerance) << what;
  EXPECT_LT(std::abs(std::remainder(a.yaw - b.yaw, 2 * M_PI)), kTolerance) << what;
}

void expect_same_cloud(const features::OrganizedCloud& a, const features::OrganizedCloud& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.points.size(), b.points.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const float x = a.points[i][k], y = b.points[i][k];
      if (!(x == y || (std::isnan(x) && std::isnan(y)))) ++differ;
    }
  }
  EXPECT_EQ(differ, 0u);
}

class BagRoundTrip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::path(::testing::TempDir()) /
                                     ("anchoring_bag_round_trip_" + std::to_string(::getpid())));
    std::filesystem::remove_all(*dir_);
    try {
      simulate_dataset(small_scene(), *dir_ / "sim");
    } catch (const std::exception& e) {
      skip_ = new std::string(e.what());  // a build without PCL writes no clouds
      return;
    }
    if (!bag::built_with_rosbag()) {
      skip_ = new std::string(bag::without_rosbag_message());
      return;
    }
    bag::export_bag(original(), bag_file());
    bag::import_bag(bag_file(), imported());
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete skip_;
  }
  void SetUp() override {
    if (skip_) GTEST_SKIP() << *skip_;
  }
  static std::filesystem::path original() { return *dir_ / "sim" / "scene_01"; }
  static std::filesystem::path bag_file() { return *dir_ / "scene_01.bag"; }
  static std::filesystem::path imported() { return *dir_ / "imported"; }

  static std::filesystem::path* dir_;
  static std::string* skip_;
};
std::filesystem::path* BagRoundTrip::dir_ = nullptr;
std::string* BagRoundTrip::skip_ = nullptr;

TEST_F(BagRoundTrip, RecordingComesBackEqual) {
  RecordingReader a(original());
  RecordingReader b(imported());
  EXPECT_EQ(a.header().scene, b.header().scene);
  EXPECT_EQ(a.header().categories, b.header().categories);
  ASSERT_TRUE(a.header().camera && b.header().camera);
  const auto& ka = *a.header().camera;
  const auto& kb = *b.header().camera;
  EXPECT_EQ(std::tie(ka.width, ka.height, ka.fx, ka.fy, ka.cx, ka.cy, ka.min_depth, ka.max_depth),
            std::tie(kb.width, kb.height, kb.fx, kb.fy, kb.cx, kb.cy, kb.min_depth, kb.max_depth));
  int frames = 0, clouds = 0, fluents = 0, truths = 0, detections = 0, with_truth = 0;
  while (true) {
    auto ia = a.next();
    auto ib = b.next();
    ASSERT_EQ(ia.has_value(), ib.has_value()) << "line " << a.line_number();
    if (!ia) break;
    ASSERT_EQ(ia->index(), ib->index()) << "line " << a.line_number();
    const std::string at = "line " + std::to_string(a.line_number());
    if (const auto* fa = std::get_if<Frame>(&*ia)) {
      const auto& fb = std::get<Frame>(*ib);
      ++frames;
      EXPECT_NEAR(fa->stamp, fb.stamp, kTolerance) << at;
      EXPECT_LT((fa->camera_pose.position - fb.camera_pose.position).norm(), kTolerance) << at;
      EXPECT_LT((fa->camera_pose.orientation.coeffs() - fb.camera_pose.orientation.coeffs()).norm(), kTolerance) << at;
      ASSERT_EQ(fa->table.has_value(), fb.table.has_value()) << at;
      if (fa->table) {
        EXPECT_NEAR(fa->table->height, fb.table->height, kTolerance) << at;
        ASSERT_EQ(fa->table->polygon.size(), fb.table->polygon.size()) << at;
        for (std::size_t i = 0; i < fa->table->polygon.size(); ++i) {
          EXPECT_LT((fa->table->polygon[i] - fb.table->polygon[i]).norm(), kTolerance) << at;
        }
      }
      ASSERT_EQ(fa->cloud.has_value(), fb.cloud.has_value()) << at;
      if (fa->cloud) {
        ++clouds;
        expect_same_cloud(a.load_cloud(*fa), b.load_cloud(fb));
      }
      ASSERT_EQ(fa->detections.size(), fb.detections.size()) << at;
      for (std::size_t i = 0; i < fa->detections.size(); ++i) {
        const Detection& da = fa->detections[i];
        const Detection& db = fb.detections[i];
        ++detections;
        EXPECT_EQ(da.track_id, db.track_id) << at;
        expect_box_near(da.box, db.box, at);
        ASSERT_EQ(da.confidences.size(), db.confidences.size());
        for (std::size_t c = 0; c < da.confidences.size(); ++c) {
          EXPECT_NEAR(da.confidences[c], db.confidences[c], kTolerance) << at;
        }
        ASSERT_EQ(da.truth.has_value(), db.truth.has_value()) << at;
        if (da.truth) {
          ++with_truth;
          EXPECT_EQ(da.truth->object, db.truth->object) << at;
          EXPECT_EQ(da.truth->category, db.truth->category) << at;
        }
      }
    } else if (const auto* la = std::get_if<FluentLine>(&*ia)) {
      const auto& lb = std::get<FluentLine>(*ib);
      ++fluents;
      EXPECT_EQ(la->stamp, lb.stamp);
      EXPECT_EQ(la->name, lb.name);
      EXPECT_EQ(la->category, lb.category);
      expect_box_near(la->box, lb.box, at);
    } else {
      const auto& ta = std::get<TruthLine>(*ia);
      const auto& tb = std::get<TruthLine>(*ib);
      ++truths;
      EXPECT_EQ(ta.stamp, tb.stamp);
      EXPECT_EQ(ta.removed, tb.removed);
    }
  }
  // The scene has all of it.
  EXPECT_GT(frames, 20);
  EXPECT_GT(clouds, 5);
  EXPECT_GT(detections, 50);
  EXPECT_GT(with_truth, 0);
  EXPECT_EQ(fluents, 2);
  EXPECT_GE(truths, 1);
}

std::string events_of(const std::filesystem::path& recording, const AnchoringModel& model) {
  RecordingReader reader(recording);
  AnchoringSystem system(model, AnchoringOptions{}, reader.header().camera);
  std::ostringstream out;
  EventLogObserver log(out, model.categories);
  RunObserver* observers[] = {&log};
  run_recording(reader, system, observers);
  return out.str();
}

TEST_F(BagRoundTrip, RunGivesTheSameEvents) {
  TrainingData data;
  {
    RecordingReader reader(original());
    collect_training_data(reader, {}, data);
  }
  AnchoringTrainingOptions options;
  options.objective.num_threads = 1;
  options.trainer.max_evaluations = 100;
  const SimilarityModel svm = train_similarity_model(data, options);
  data.graphs = crf_training_graphs(data, svm, {original()}, options, AnchoringOptions{});
  const AnchoringModel model = train_anchoring_model(data, options);
  const std::string a = events_of(original(), model);
  const std::string b = events_of(imported(), model);
  EXPECT_GT(std::count(a.begin(), a.end(), '\n'), 10);
  EXPECT_EQ(a, b);
}

TEST_F(BagRoundTrip, ImportRefusesToOverwriteARecordingWithoutForce) {
  try {
    bag::import_bag(bag_file(), imported());
    FAIL() << "overwrote";
  } catch (const bag::BagError& e) {
    EXPECT_NE(std::string(e.what()).find("already holds a recording (--force replaces it)"), std::string::npos)
        << e.what();
  }
  bag::ImportOptions o;
  o.force = true;
  const auto s = bag::import_bag(bag_file(), imported(), o);
  EXPECT_GT(s.frames, 0);
  RecordingReader check(imported());
  EXPECT_EQ(check.header().scene, "scene_01");
}

}  // namespace
}  // namespace anchoring
