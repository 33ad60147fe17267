// Bags made message by message (through the bag part's own ROS layer): what
// import_bag reads from a foreign bag (transform chains, interpolation, the
// confidence variants, defaults), and the one-line errors that name the
// topic, the message index and the stamp.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <unistd.h>

#include "anchoring/bag/bag_import.hpp"
#include "anchoring/recording_reader.hpp"
#include "ros_bag_io.hpp"

namespace anchoring::bag {
namespace {

using namespace ros_io;

constexpr std::int64_t kSecond = 1'000'000'000;

class ForeignBag : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!built_with_rosbag()) GTEST_SKIP() << without_rosbag_message();
    dir_ =
        std::filesystem::path(::testing::TempDir()) / ("anchoring_bag_malformed_" + std::to_string(::getpid()) + "_" +
                                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path bag() const { return dir_ / "robot.bag"; }
  std::filesystem::path out() const { return dir_ / "recording"; }

  void write(const std::function<void(BagWriter&)>& body) const {
    BagWriter w(bag().string(), Compression::kNone);
    body(w);
    w.close();
  }
  std::string import_error(const ImportOptions& o = {}) const {
    try {
      import_bag(bag(), out(), o);
    } catch (const BagError& e) {
      EXPECT_FALSE(std::filesystem::exists(out())) << "left a partial output";
      return e.what();
    }
    return "imported";
  }

  static TfMessage tf(const std::string& parent, const std::string& child, std::int64_t t, double x) {
    TransformStamped s;
    s.header.stamp_ns = t;
    s.header.frame_id = parent;
    s.child_frame_id = child;
    s.translation = Vector3{x, 0, 0};
    s.rotation = Quaternion{0, 0, 0, 1};
    return TfMessage{{s}};
  }
  static Marker cube(std::int64_t t, int id, const std::string& text, const std::string& frame = "map") {
    Marker m;
    m.header.stamp_ns = t;
    m.header.frame_id = frame;
    m.ns = "objects";
    m.id = id;
    m.type = Marker::kCube;
    m.position = Vector3{1, 2, 0.8};
    m.orientation = Quaternion{0, 0, 0, 1};
    m.scale = Vector3{0.1, 0.1, 0.1};
    m.text = text;
    return m;
  }

  std::filesystem::path dir_;
};

TEST_F(ForeignBag, ReadsChainsInterpolationAndTextVariants) {
  write([](BagWriter& w) {
    w.write("/tf_static", kSecond, tf("base_link", "camera_rgb_optical_frame", 0, 0.5));
    w.write("/tf", kSecond, tf("map", "base_link", kSecond, 0.0));
    w.write("/tf", 3 * kSecond, tf("map", "base_link", 3 * kSecond, 2.0));
    MarkerArray a{{cube(2 * kSecond, 7, "mug: 0.7, fork: 0.2"), cube(2 * kSecond, 8, R"({"fork": 0.9})")}};
    Marker label = cube(2 * kSecond, 9, "not a detection");
    label.type = Marker::kTextViewFacing;
    a.markers.push_back(label);
    w.write("/anchoring/detections", 2 * kSecond, a);
    MarkerArray b{{cube(2500'000'000, 7, "mug")}};
    w.write("/anchoring/detections", 2500'000'000, b);
  });
  ImportOptions o;
  o.camera_frame = "camera_rgb_optical_frame";
  const ImportSummary s = import_bag(bag(), out(), o);
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(s.detections, 3);
  EXPECT_EQ(s.scene, "robot");  // the bag's file name
  EXPECT_EQ(s.categories, (std::vector<std::string>{"mug", "fork"}));
  RecordingReader r(out());
  const auto first = std::get<Frame>(*r.next());
  EXPECT_DOUBLE_EQ(first.stamp, 2.0);
  EXPECT_NEAR(first.camera_pose.position.x(), 1.5, 1e-12);  // halfway plus the static 0.5
  ASSERT_EQ(first.detections.size(), 2u);
  EXPECT_EQ(first.detections[0].track_id, 7);
  EXPECT_EQ(first.detections[0].confidences, (std::vector<double>{0.7, 0.2}));
  EXPECT_EQ(first.detections[1].confidences, (std::vector<double>{0.0, 0.9}));
  EXPECT_FALSE(r.header().camera.has_value());
  const auto second = std::get<Frame>(*r.next());
  EXPECT_NEAR(second.camera_pose.position.x(), 2.0, 1e-12);
  EXPECT_EQ(second.detections[0].confidences, (std::vector<double>{1.0, 0.0}));
}

TEST_F(ForeignBag, MissingTfNamesTheTopics) {
  write([](BagWriter& w) { w.write("/anchoring/detections", kSecond, MarkerArray{{cube(kSecond, 1, "mug")}}); });
  const std::string e = import_error();
  EXPECT_NE(e.find("no messages on topic /tf or /tf_static (tf2_msgs/TFMessage: the camera pose)"), std::string::npos)
      << e;
  EXPECT_NE(e.find("/anchoring/detections (visualization_msgs/MarkerArray, 1)"), std::string::npos) << e;
}

TEST_F(ForeignBag, MissingDetectionsTopicIsNamed) {
  write([](BagWriter& w) { w.write("/tf", kSecond, tf("map", "camera", kSecond, 0)); });
  const std::string e = import_error();
  EXPECT_NE(e.find("no messages on topic /anchoring/detections"), std::string::npos) << e;
  EXPECT_NE(e.find("--detections-topic"), std::string::npos) << e;
}

TEST_F(ForeignBag, PoseOutsideTheTransformsNamesMessageAndStamp) {
  write([](BagWriter& w) {
    w.write("/tf", kSecond, tf("map", "camera", kSecond, 0));
    w.write("/tf", 2 * kSecond, tf("map", "camera", 2 * kSecond, 1));
    w.write("/anchoring/detections", kSecond, MarkerArray{{cube(kSecond, 1, "mug")}});
    w.write("/anchoring/detections", 3 * kSecond, MarkerArray{{cube(3 * kSecond, 1, "mug")}});
  });
  const std::string e = import_error();
  EXPECT_NE(e.find("topic /anchoring/detections message 1 (stamp 3.000000000 s): no transform from 'camera' to 'map' "
                   "for the camera pose"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("known only from 1.000000000 to 2.000000000 s"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "one line";
  ImportOptions o;
  o.tf_tolerance = 1.0;
  EXPECT_EQ(import_error(o), "imported");
}

TEST_F(ForeignBag, BadDetectionsAreNamed) {
  write([](BagWriter& w) {
    w.write("/tf", kSecond, tf("map", "camera", kSecond, 0));
    w.write("/anchoring/detections", kSecond, MarkerArray{{cube(kSecond, 1, "mug: 0.5"), cube(kSecond, 2, "mug: -1")}});
  });
  std::string e = import_error();
  EXPECT_NE(e.find("topic /anchoring/detections message 0 (stamp 1.000000000 s): marker 1 (ns 'objects', id 2): "
                   "confidences in its text: negative confidence"),
            std::string::npos)
      << e;

  write([](BagWriter& w) {
    w.write("/tf", kSecond, tf("map", "camera", kSecond, 0));
    w.write("/anchoring/detections", kSecond, MarkerArray{{cube(kSecond, 4, "mug"), cube(kSecond, 4, "mug")}});
  });
  e = import_error();
  EXPECT_NE(e.find("track id 4 appears twice in the frame"), std::string::npos) << e;

  write([](BagWriter& w) {
    w.write("/tf", kSecond, tf("map", "camera", kSecond, 0));
    w.write("/anchoring/detections", kSecond, MarkerArray{{cube(kSecond, 4, "[0.2, 0.8]")}});
  });
  e = import_error();
  EXPECT_NE(e.find("the confidences are a list, so the category names must be given (--categories)"), std::string::npos)
      << e;
  ImportOptions o;
  o.categories = {"mug", "fork"};
  EXPECT_EQ(import_error(o), "imported");
  std::filesystem::remove_all(out());

  write([](BagWriter& w) {
    w.write("/tf", kSecond, tf("map", "camera", kSecond, 0));
    Marker tilted = cube(kSecond, 4, "mug");
    tilted.orientation = Quaternion{0.3826834, 0, 0, 0.9238795};  // 45 degrees about x
    w.write("/anchoring/detections", kSecond, MarkerArray{{tilted}});
  });
  e = import_error();
  EXPECT_NE(e.find("the box is tilted by 45.0 degrees"), std::string::npos) << e;

  write([](BagWriter& w) {
    w.write("/tf", kSecond, tf("map", "camera", kSecond, 0));
    w.write("/anchoring/detections", kSecond, MarkerArray{{cube(kSecond, 4, "mug", "odom")}});
  });
  e = import_error();
  EXPECT_NE(e.find("no transform from 'odom' to 'map' for the boxes"), std::string::npos) << e;
}

TEST_F(ForeignBag, WrongTypeAndBadCloudsAreNamed) {
  write([](BagWriter& w) { w.write("/anchoring/detections", kSecond, StringMessage{"mug"}); });
  std::string e = import_error();
  EXPECT_NE(e.find("topic /anchoring/detections is of type std_msgs/String, expected visualization_msgs/MarkerArray"),
            std::string::npos)
      << e;

  write([](BagWriter& w) {
    w.write("/tf", kSecond, tf("map", "camera", kSecond, 0));
    w.write("/anchoring/detections", kSecond, MarkerArray{{cube(kSecond, 1, "mug")}});
    PointCloud2 c;
    c.header.stamp_ns = kSecond;
    c.header.frame_id = "camera";
    c.width = 4;
    c.height = 3;
    c.point_step = 12;
    c.row_step = 48;
    c.fields = {
        {"x", 0, PointField::kFloat32, 1}, {"y", 4, PointField::kFloat32, 1}, {"z", 8, PointField::kFloat32, 1}};
    c.data.assign(12 * 12, 0);
    w.write("/camera/depth/points", kSecond, c);
  });
  e = import_error();
  EXPECT_NE(e.find("clouds on /camera/depth/points but no sensor_msgs/CameraInfo on /camera/depth/camera_info"),
            std::string::npos)
      << e;

  write([](BagWriter& w) {
    w.write("/tf", kSecond, tf("map", "camera", kSecond, 0));
    w.write("/anchoring/detections", kSecond, MarkerArray{{cube(kSecond, 1, "mug")}});
    CameraInfo info;
    info.header.frame_id = "camera";
    info.width = 5;
    info.height = 3;
    info.K = {100, 0, 2, 0, 100, 1.5, 0, 0, 1};
    w.write("/camera/depth/camera_info", kSecond, info);
    PointCloud2 c;
    c.header.stamp_ns = kSecond;
    c.header.frame_id = "camera";
    c.width = 4;
    c.height = 3;
    c.point_step = 12;
    c.row_step = 48;
    c.fields = {
        {"x", 0, PointField::kFloat32, 1}, {"y", 4, PointField::kFloat32, 1}, {"z", 8, PointField::kFloat32, 1}};
    c.data.assign(12 * 12, 0);
    w.write("/camera/depth/points", kSecond, c);
  });
  e = import_error();
  EXPECT_NE(
      e.find("topic /camera/depth/points message 0 (stamp 1.000000000 s): the cloud is 4x3 but the camera is 5x3"),
      std::string::npos)
      << e;
}

}  // namespace
}  // namespace anchoring::bag
