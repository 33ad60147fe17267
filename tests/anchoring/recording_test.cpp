#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "pgm/output_file.hpp"
#include "anchoring/point_cloud_io.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/recording_writer.hpp"

namespace fs = std::filesystem;
using namespace anchoring;

namespace {

const std::vector<std::string> kCats{"sugar_pot", "milk_pot", "coffee_jug", "mug",       "dish",
                                     "fork",      "knife",    "spoon",      "table_sign"};

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("recording_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

CameraIntrinsics tiny_camera() {
  CameraIntrinsics k;
  k.width = 4;
  k.height = 3;
  k.fx = k.fy = 3.0;
  k.cx = 1.5;
  k.cy = 1.0;
  return k;
}

const std::string kHeader =
    R"({"type": "header", "format": "anchoring-recording", "version": 1, "scene": "s", )"
    R"("categories": ["a", "b", "c"], "camera": {"width": 4, "height": 3, "fx": 3.0, "fy": 3.0, )"
    R"("cx": 1.5, "cy": 1.0, "min_depth": 0.3, "max_depth": 4.0}})";
const std::string kPose = R"("camera_pose": {"position": [0, 0, 1], "orientation": [0, 0, 0, 1]})";

std::string frame(double stamp, const std::string& detections, const std::string& extra = "") {
  return R"({"type": "frame", "stamp": )" + std::to_string(stamp) + ", " + kPose + extra + R"(, "detections": [)" +
         detections + "]}";
}
const std::string kDet =
    R"({"track_id": 1, "box": {"center": [1, 2, 0.8], "size": [0.1, 0.1, 0.1], "yaw": 0}, "confidences": [0.2, 0.5, 0.3]})";

fs::path write_recording(const std::string& name, const std::vector<std::string>& lines) {
  const auto dir = fresh_dir(name);
  std::ofstream out(dir / "recording.jsonl");
  for (const auto& l : lines) out << l << '\n';
  return dir;
}

// Reads the whole recording; returns the error (line, problem) or fails the test.
RecordingError read_error(const fs::path& dir) {
  try {
    RecordingReader reader(dir);
    while (reader.next()) {}
  } catch (const RecordingError& e) {
    return e;
  }
  ADD_FAILURE() << "no RecordingError for " << dir;
  return RecordingError(dir, -1, "none");
}

void expect_error(const std::string& name, const std::vector<std::string>& lines, std::int64_t line,
                  const std::string& problem_part) {
  const auto e = read_error(write_recording(name, lines));
  EXPECT_EQ(e.line(), line) << e.what();
  EXPECT_NE(e.problem().find(problem_part), std::string::npos) << "problem: " << e.problem();
  EXPECT_NE(std::string(e.what()).find("recording.jsonl:" + std::to_string(line) + ":"), std::string::npos) << e.what();
}

features::OrganizedCloud tiny_cloud() {
  features::OrganizedCloud c(4, 3);
  for (int v = 0; v < 3; ++v) {
    for (int u = 0; u < 4; ++u) c.at(u, v) = Eigen::Vector3f(0.1f * u, 0.2f * v, 1.0f + 0.25f * u);
  }
  c.at(2, 1) = Eigen::Vector3f::Constant(std::nanf(""));
  return c;
}

}  // namespace

TEST(RecordingRoundTrip, EveryLineTypeIsReadBackAsWritten) {
  const auto dir = fresh_dir("roundtrip");
  RecordingHeader h;
  h.scene = "scene_x";
  h.categories = kCats;
  h.camera = tiny_camera();

  FluentLine fl{0.0, "mug1", "mug", {}};
  fl.box.center = {5.59, 10.29, 0.75};
  fl.box.size = {0.07, 0.094, 0.084};
  fl.box.yaw = -1.4;

  Frame f1;
  f1.stamp = 0.5;
  f1.camera_pose.position = {1.2, 0.4, 1.1};
  f1.camera_pose.orientation = Eigen::Quaterniond(0.5, -0.8660254037844386, 0.0, 0.0);
  f1.table = features::Table::from_polygon({{0, 0}, {1.6, 0}, {1.6, 0.9}, {0.8, 1.3}, {0, 0.9}}, 0.74);
  Detection d1;
  d1.track_id = 17;
  d1.box.center = {0.81, 0.33, 0.79};
  d1.box.size = {0.1, 0.08, 0.09};
  d1.box.yaw = 0.3;
  d1.confidences = {0.02, 0.05, 0.01, 0.8, 0.02, 0.03, 0.03, 0.02, 0.02};
  d1.truth = DetectionTruth{std::string("mug_2"), std::string("mug")};
  Detection d2 = d1;  // artifact without track id
  d2.track_id.reset();
  d2.truth = DetectionTruth{std::nullopt, std::nullopt};
  Detection d3 = d1;  // no truth at all
  d3.track_id = 18;
  d3.truth.reset();
  f1.detections = {d1, d2, d3};

  Frame f2;
  f2.stamp = 1.0;
  f2.camera_pose = f1.camera_pose;
  TruthLine t{1.25, {"mug_2", "fork_1"}};

  const auto cloud = tiny_cloud();
  {
    RecordingWriter w(dir, h);
    w.write(fl);
    w.write(f1, &cloud);
    w.write(RecordingItem(f2));
    w.write(t);
    EXPECT_FALSE(fs::exists(dir / "recording.jsonl"));  // only after close
    w.close();
    EXPECT_EQ(w.frames_written(), 2);
    EXPECT_EQ(w.clouds_written(), 1);
  }
  ASSERT_TRUE(fs::exists(dir / "recording.jsonl"));
  EXPECT_FALSE(fs::exists(pgm::temporary_path_for(dir / "recording.jsonl")));

  RecordingReader r(dir);
  EXPECT_EQ(r.header().scene, "scene_x");
  EXPECT_EQ(r.header().categories, kCats);
  ASSERT_TRUE(r.header().camera);
  EXPECT_EQ(r.header().camera->width, 4);
  EXPECT_EQ(r.header().camera->cx, 1.5);

  auto i1 = r.next();
  ASSERT_TRUE(i1 && std::holds_alternative<FluentLine>(*i1));
  const auto& rf = std::get<FluentLine>(*i1);
  EXPECT_EQ(rf.name, "mug1");
  EXPECT_EQ(rf.category, "mug");
  EXPECT_EQ(rf.box.center, fl.box.center);
  EXPECT_EQ(rf.box.size, fl.box.size);
  EXPECT_EQ(rf.box.yaw, fl.box.yaw);

  auto i2 = r.next();
  ASSERT_TRUE(i2 && std::holds_alternative<Frame>(*i2));
  const auto& rf1 = std::get<Frame>(*i2);
  EXPECT_EQ(rf1.stamp, 0.5);
  EXPECT_EQ(rf1.camera_pose.position, f1.camera_pose.position);
  EXPECT_NEAR(rf1.camera_pose.orientation.angularDistance(f1.camera_pose.orientation), 0.0, 1e-9);
  ASSERT_TRUE(rf1.table);
  EXPECT_EQ(rf1.table->polygon, f1.table->polygon);
  EXPECT_EQ(rf1.table->height, 0.74);
  ASSERT_TRUE(rf1.cloud);
  ASSERT_EQ(rf1.detections.size(), 3u);
  EXPECT_EQ(rf1.detections[0].track_id, 17);
  EXPECT_EQ(rf1.detections[0].box.center, d1.box.center);
  EXPECT_EQ(rf1.detections[0].confidences, d1.confidences);
  ASSERT_TRUE(rf1.detections[0].truth);
  EXPECT_EQ(rf1.detections[0].truth->object, "mug_2");
  EXPECT_EQ(rf1.detections[0].truth->category, "mug");
  EXPECT_FALSE(rf1.detections[1].track_id);
  ASSERT_TRUE(rf1.detections[1].truth);
  EXPECT_TRUE(rf1.detections[1].truth->is_artifact());
  EXPECT_FALSE(rf1.detections[2].truth);

  const auto back = r.load_cloud(rf1);
  ASSERT_EQ(back.points.size(), cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (!features::OrganizedCloud::is_valid(cloud.points[i])) {
      EXPECT_FALSE(features::OrganizedCloud::is_valid(back.points[i]));
    } else {
      EXPECT_EQ(back.points[i], cloud.points[i]);
    }
  }

  auto i3 = r.next();
  ASSERT_TRUE(i3 && std::holds_alternative<Frame>(*i3));
  EXPECT_FALSE(std::get<Frame>(*i3).table);
  EXPECT_FALSE(std::get<Frame>(*i3).cloud);
  EXPECT_TRUE(std::get<Frame>(*i3).detections.empty());
  auto i4 = r.next();
  ASSERT_TRUE(i4 && std::holds_alternative<TruthLine>(*i4));
  EXPECT_EQ(std::get<TruthLine>(*i4).removed, t.removed);
  EXPECT_EQ(stamp_of(*i4), 1.25);
  EXPECT_FALSE(r.next());
  EXPECT_EQ(r.line_number(), 5);
}

TEST(RecordingWriter, LeavesNothingBehindWhenNotClosed) {
  const auto dir = fresh_dir("unclosed");
  {
    RecordingHeader h;
    h.scene = "s";
    h.categories = {"a"};
    RecordingWriter w(dir, h);
    Frame f;
    w.write(f);
  }
  EXPECT_FALSE(fs::exists(dir / "recording.jsonl"));
  EXPECT_FALSE(fs::exists(pgm::temporary_path_for(dir / "recording.jsonl")));
}

TEST(RecordingWriter, RejectsWhatWouldBeUnreadable) {
  const auto dir = fresh_dir("writer_checks");
  RecordingHeader h;
  h.scene = "s";
  h.categories = {"a", "b"};
  RecordingWriter w(dir, h);
  Frame f;
  f.stamp = 1.0;
  Detection d;
  d.confidences = {1.0};
  f.detections = {d};
  EXPECT_THROW(w.write(f), RecordingWriteError);
  f.detections.clear();
  w.write(f);
  EXPECT_THROW(w.write(f), RecordingWriteError);  // same stamp
  const auto cloud = tiny_cloud();
  f.stamp = 2.0;
  EXPECT_THROW(w.write(f, &cloud), RecordingWriteError);  // no camera in the header
}

TEST(RecordingReader, IgnoresUnknownFieldsAndBlankLines) {
  const auto dir = write_recording(
      "unknown", {kHeader, "",
                  frame(0.0,
                        R"({"box": {"center": [1, 2, 0.8], "size": [0.1, 0.1, 0.1], "yaw": 0, "roll": 2}, )"
                        R"("confidences": [0.2, 0.5, 0.3], "color": "red"})",
                        R"(, "odometry": [1, 2])")});
  RecordingReader r(dir);
  auto item = r.next();
  ASSERT_TRUE(item);
  EXPECT_EQ(std::get<Frame>(*item).detections.size(), 1u);
  EXPECT_EQ(r.line_number(), 3);
  EXPECT_FALSE(r.next());
}

TEST(RecordingReader, RejectsBadJsonWithTheLineNumber) {
  expect_error("badjson", {kHeader, frame(0.0, kDet), R"({"type": "frame", "stamp": 1.0,)"}, 3, "bad JSON");
}

TEST(RecordingReader, RejectsMissingFields) {
  expect_error("missing_detections", {kHeader, R"({"type": "frame", "stamp": 1.0, )" + kPose + "}"}, 2,
               "'detections': missing");
  expect_error("missing_pose", {kHeader, R"({"type": "frame", "stamp": 1.0, "detections": []})"}, 2,
               "'camera_pose': missing");
  expect_error("missing_size",
               {kHeader, frame(0.0, R"({"box": {"center": [1, 2, 0.8], "yaw": 0}, "confidences": [0.2, 0.5, 0.3]})")},
               2, "'detections[0].box.size': missing");
  expect_error("missing_stamp", {kHeader, R"({"type": "truth", "removed": []})"}, 2, "'stamp': missing");
  expect_error("missing_type", {kHeader, R"({"stamp": 1.0})"}, 2, "'type': missing");
  expect_error("truth_without_category",
               {kHeader, frame(0.0, R"({"box": {"center": [1, 2, 0.8], "size": [0.1, 0.1, 0.1], "yaw": 0}, )"
                                    R"("confidences": [0.2, 0.5, 0.3], "truth": {"object": "x_1"}})")},
               2, "category");
}

TEST(RecordingReader, RejectsConfidenceVectorsOfTheWrongLength) {
  expect_error(
      "conf_len",
      {kHeader, frame(0.0, kDet),
       frame(1.0, R"({"box": {"center": [1, 2, 0.8], "size": [0.1, 0.1, 0.1], "yaw": 0}, "confidences": [0.2, 0.5]})")},
      3, "expected 3 values");
  expect_error(
      "conf_negative",
      {kHeader,
       frame(0.0,
             R"({"box": {"center": [1, 2, 0.8], "size": [0.1, 0.1, 0.1], "yaw": 0}, "confidences": [0.2, -0.5, 1]})")},
      2, "negative confidence");
}

TEST(RecordingReader, RejectsNegativeSizes) {
  expect_error(
      "neg_size",
      {kHeader,
       frame(
           0.0,
           R"({"box": {"center": [1, 2, 0.8], "size": [0.1, -0.1, 0.1], "yaw": 0}, "confidences": [0.2, 0.5, 0.3]})")},
      2, "'detections[0].box.size[1]': negative size");
  expect_error(
      "neg_size_fluent",
      {kHeader,
       R"({"type": "fluent", "stamp": 0, "name": "m", "category": "a", "box": {"center": [0, 0, 0], "size": [-1, 1, 1], "yaw": 0}})"},
      2, "negative size");
}

TEST(RecordingReader, RejectsNanAndInfinity) {
  expect_error(
      "nan",
      {kHeader,
       frame(
           0.0,
           R"({"box": {"center": [NaN, 2, 0.8], "size": [0.1, 0.1, 0.1], "yaw": 0}, "confidences": [0.2, 0.5, 0.3]})")},
      2, "non-finite number");
  expect_error(
      "inf",
      {kHeader,
       frame(
           0.0,
           R"({"box": {"center": [1e999, 2, 0.8], "size": [0.1, 0.1, 0.1], "yaw": 0}, "confidences": [0.2, 0.5, 0.3]})")},
      2, "not a finite number");
  expect_error(
      "null_number",
      {kHeader,
       frame(
           0.0,
           R"({"box": {"center": [1, 2, 0.8], "size": [0.1, 0.1, 0.1], "yaw": null}, "confidences": [0.2, 0.5, 0.3]})")},
      2, "expected a number, found null");
}

TEST(RecordingReader, RejectsStampsThatDoNotIncrease) {
  expect_error("equal_stamps", {kHeader, frame(1.0, ""), frame(1.0, "")}, 3, "does not increase");
  expect_error("earlier_truth", {kHeader, frame(1.0, ""), R"({"type": "truth", "stamp": 0.5, "removed": []})"}, 3,
               "time order");
}

TEST(RecordingReader, RejectsDuplicateTrackIdsInAFrame) {
  expect_error("duplicate", {kHeader, frame(0.0, kDet + ", " + kDet)}, 2, "twice");
}

TEST(RecordingReader, RejectsMissingCloudFiles) {
  expect_error("missing_cloud", {kHeader, frame(0.0, "", R"(, "cloud": "clouds/000001.pcd")")}, 2, "does not exist");
}

TEST(RecordingReader, RejectsCloudsWhoseSizeDoesNotMatchTheCamera) {
  const auto dir = write_recording("cloud_size", {kHeader, frame(0.0, "", R"(, "cloud": "clouds/big.pcd")")});
  fs::create_directories(dir / "clouds");
  CameraIntrinsics big = tiny_camera();
  big.width = 5;
  write_point_cloud(dir / "clouds" / "big.pcd", features::OrganizedCloud(5, 3), big);
  const auto e = read_error(dir);
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(e.problem().find("is 5x3 but the camera is 4x3"), std::string::npos) << e.problem();
  EXPECT_THROW(read_point_cloud(dir / "clouds" / "big.pcd", tiny_camera()), PointCloudError);
  EXPECT_THROW(write_point_cloud(dir / "clouds" / "x.pcd", features::OrganizedCloud(5, 3), tiny_camera()),
               PointCloudError);
}

TEST(RecordingReader, RejectsBadHeaders) {
  expect_error("no_header", {frame(0.0, "")}, 1, "expected a header line first");
  expect_error(
      "version",
      {R"({"type": "header", "format": "anchoring-recording", "version": 2, "scene": "s", "categories": ["a"]})"}, 1,
      "unsupported version 2");
  expect_error("format", {R"({"type": "header", "format": "other", "version": 1, "scene": "s", "categories": ["a"]})"},
               1, "'format'");
  expect_error("no_categories",
               {R"({"type": "header", "format": "anchoring-recording", "version": 1, "scene": "s", "categories": []})"},
               1, "at least one category");
  expect_error(
      "dup_categories",
      {R"({"type": "header", "format": "anchoring-recording", "version": 1, "scene": "s", "categories": ["a", "a"]})"},
      1, "duplicate category");
  expect_error(
      "bad_camera",
      {R"({"type": "header", "format": "anchoring-recording", "version": 1, "scene": "s", "categories": ["a"], "camera": {"width": 4}})"},
      1, "'camera.height': missing");
  expect_error("empty", {}, 0, "empty file");
  expect_error("second_header", {kHeader, kHeader}, 2, "second header");
  expect_error("unknown_type", {kHeader, R"({"type": "odometry", "stamp": 0})"}, 2, "unknown line type");
  expect_error(
      "cloud_without_camera",
      {R"({"type": "header", "format": "anchoring-recording", "version": 1, "scene": "s", "categories": ["a", "b", "c"]})",
       frame(0.0, "", R"(, "cloud": "c.pcd")")},
      2, "no camera");
  expect_error(
      "unknown_category",
      {kHeader,
       R"({"type": "fluent", "stamp": 0, "name": "m", "category": "mug", "box": {"center": [0, 0, 0], "size": [1, 1, 1], "yaw": 0}})"},
      2, "unknown category 'mug'");
  expect_error(
      "bad_quaternion",
      {kHeader,
       R"({"type": "frame", "stamp": 1.0, "camera_pose": {"position": [0, 0, 1], "orientation": [0, 0, 0, 2]}, "detections": []})"},
      2, "unit quaternion");
}

TEST(RecordingReader, ReportsAMissingDirectory) {
  try {
    RecordingReader r(fs::temp_directory_path() / "no_such_recording_dir_xyz");
    FAIL();
  } catch (const RecordingError& e) {
    EXPECT_NE(e.problem().find("not a recording directory"), std::string::npos);
  }
  const auto dir = fresh_dir("nofile");
  EXPECT_THROW(RecordingReader r(dir), RecordingError);
}

TEST(RecordingReader, ReadsTheProjectFixtureWithItsCloud) {
  RecordingReader r(fs::path(CA_SOURCE_DIR) / "data/fixtures/recordings/tiny");
  EXPECT_EQ(r.header().scene, "tiny");
  EXPECT_EQ(r.header().categories.size(), 9u);
  std::vector<RecordingItem> items;
  while (auto it = r.next()) items.push_back(*it);
  ASSERT_EQ(items.size(), 4u);
  const auto& f = std::get<Frame>(items[1]);
  ASSERT_TRUE(f.cloud);
  const auto cloud = r.load_cloud(f);
  EXPECT_EQ(cloud.width, 4);
  EXPECT_FLOAT_EQ(cloud.at(2, 1).z(), 1.5f);
  EXPECT_FALSE(features::OrganizedCloud::is_valid(cloud.at(1, 1)));
  EXPECT_FLOAT_EQ(cloud.at(3, 2).z(), 2.0f);
  const auto& f2 = std::get<Frame>(items[2]);
  ASSERT_EQ(f2.detections.size(), 2u);
  EXPECT_FALSE(f2.detections[1].track_id);
  EXPECT_TRUE(f2.detections[1].truth->is_artifact());
  EXPECT_EQ(std::get<TruthLine>(items[3]).removed, std::vector<std::string>{"mug_1"});
}

TEST(RecordingReader, ReadsTheSharedExampleRecording) {
  const fs::path dir = fs::path(CA_SHARED_DIR) / "docs/example-recording";
  if (!fs::exists(dir / "recording.jsonl")) GTEST_SKIP() << "shared example recording not present at " << dir;
  RecordingReader r(dir);
  EXPECT_EQ(r.header().scene, "example");
  int frames = 0, fluents = 0, truths = 0, artifacts = 0;
  std::vector<std::int64_t> ids;
  while (auto it = r.next()) {
    if (auto* f = std::get_if<Frame>(&*it)) {
      ++frames;
      for (const auto& d : f->detections) {
        ids.push_back(*d.track_id);
        artifacts += d.truth && d.truth->is_artifact();
      }
    }
    fluents += std::holds_alternative<FluentLine>(*it);
    truths += std::holds_alternative<TruthLine>(*it);
  }
  EXPECT_EQ(frames, 2);
  EXPECT_EQ(fluents, 1);
  EXPECT_EQ(truths, 1);
  EXPECT_EQ(artifacts, 1);
  EXPECT_EQ(ids, (std::vector<std::int64_t>{1, 2, 1, 3}));
}

TEST(RecordingReader, RejectsSceneNamesThatWouldBecomePaths) {
  const std::string head = R"({"type": "header", "format": "anchoring-recording", "version": 1, "scene": )";
  const std::string tail = R"(, "categories": ["a"]})";
  expect_error("scene_up", {head + R"("../../x")" + tail}, 1, "path separator");
  expect_error("scene_abs", {head + R"("/tmp/x")" + tail}, 1, "path separator");
  expect_error("scene_back", {head + R"("a\\b")" + tail}, 1, "path separator");
  expect_error("scene_dotdot", {head + R"("..")" + tail}, 1, "is not a name");
  expect_error("scene_ctrl", {head + R"("a\nb")" + tail}, 1, "control character");
  EXPECT_EQ(scene_name_problem("scene_03"), "");
  EXPECT_EQ(scene_name_problem("table 2 (kitchen)"), "");
}

TEST(RecordingReader, RejectsCloudPathsThatLeaveTheRecordingDirectory) {
  expect_error("cloud_escape", {kHeader, frame(0.0, "", R"(, "cloud": "../../../../etc/passwd")")}, 2,
               "leads out of the recording directory");
  expect_error("cloud_inner_escape", {kHeader, frame(0.0, "", R"(, "cloud": "clouds/../../x.pcd")")}, 2,
               "leads out of the recording directory");
  expect_error("cloud_absolute", {kHeader, frame(0.0, "", R"(, "cloud": "/etc/passwd")")}, 2, "is absolute");
  EXPECT_EQ(cloud_path_problem("clouds/000001.pcd"), "");
  EXPECT_EQ(cloud_path_problem("clouds/../clouds/000001.pcd"), "");
  EXPECT_EQ(cloud_path_problem("./a.pcd"), "");
}

TEST(RecordingWriter, RefusesASceneNameThatIsAPath) {
  RecordingHeader h;
  h.scene = "../escape";
  h.categories = {"a"};
  EXPECT_THROW(RecordingWriter(fs::temp_directory_path() / "recording_writer_bad_scene", h), RecordingWriteError);
}
