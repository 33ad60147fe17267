// The confidence text of detection markers and the transform tree, without
// any bag (these build without the ROS packages too).
#include <gtest/gtest.h>

#include <cmath>

#include "anchoring/bag/conventions.hpp"
#include "anchoring/bag/transform_buffer.hpp"

namespace anchoring::bag {
namespace {

const std::vector<std::string> kCategories{"mug", "fork", "dish"};

std::vector<double> parse(const std::string& text) {
  return confidence_vector(parse_confidence_text(text), kCategories);
}

TEST(ConfidenceText, WrittenAsJsonKeyedByCategoryAndReadBack) {
  const std::vector<double> c{0.1, 0.30000000000000004, 1e-17};
  const std::string text = format_confidences(kCategories, c);
  EXPECT_EQ(text.rfind("{\"mug\":0.1,\"fork\":", 0), 0u) << text;
  EXPECT_EQ(parse(text), c);  // bit for bit
}

TEST(ConfidenceText, AcceptsTheCommonVariants) {
  const std::vector<double> expected{0.8, 0.1, 0.0};
  EXPECT_EQ(parse(R"({"fork": 0.1, "mug": 0.8})"), expected);
  EXPECT_EQ(parse(R"({"scores": {"mug": 0.8, "fork": 0.1}})"), expected);
  EXPECT_EQ(parse(R"({"confidences": [0.8, 0.1, 0]})"), expected);
  EXPECT_EQ(parse("[0.8, 0.1, 0]"), expected);
  EXPECT_EQ(parse(R"([["mug", 0.8], ["fork", 0.1]])"), expected);
  EXPECT_EQ(parse(R"([{"label": "mug", "score": 0.8}, {"class": "fork", "p": 0.1}])"), expected);
  EXPECT_EQ(parse("mug: 0.8, fork: 0.1"), expected);
  EXPECT_EQ(parse("mug=0.8; fork=0.1"), expected);
  EXPECT_EQ(parse("  mug:0.8\nfork: 1e-1\n"), expected);
  EXPECT_EQ(parse("dish"), (std::vector<double>{0, 0, 1}));
}

TEST(ConfidenceText, RefusesWhatIsNotAConfidenceVector) {
  const auto problem = [](const std::string& text) {
    try {
      parse(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(problem("").find("empty text"), std::string::npos);
  EXPECT_NE(problem(R"({"mug": -0.1})").find("negative"), std::string::npos);
  EXPECT_NE(problem(R"({"cup": 0.5})").find("unknown category 'cup'"), std::string::npos);
  EXPECT_NE(problem("[0.5, 0.5]").find("a list of 2 confidences for 3 categories"), std::string::npos);
  EXPECT_NE(problem("mug: 0.5, mug: 0.2").find("given twice"), std::string::npos);
  EXPECT_NE(problem("mug: high").find("not a number"), std::string::npos);
  EXPECT_NE(problem("a mug here").find("name: value"), std::string::npos);
  EXPECT_NE(problem("{\"mug\": 0.5").find("bad JSON"), std::string::npos);
}

TEST(Stamps, NanosecondsRoundTripDecimalSeconds) {
  for (double s : {0.0, 0.5, 12.4, 1699999999.123456789, 0.30000000000000004}) {
    EXPECT_NEAR(to_seconds(to_nanoseconds(s)), s, 1e-9);
  }
  EXPECT_EQ(to_seconds(to_nanoseconds(12.4)), 12.4);
  EXPECT_EQ(format_stamp(12400000000), "12.400000000");
}

RigidTransform translation(double x, double y, double z) {
  return RigidTransform{Eigen::Vector3d(x, y, z), Eigen::Quaterniond::Identity()};
}

TEST(TransformBuffer, InterpolatesAndComposesChains) {
  TransformBuffer tf;
  EXPECT_EQ(tf.add("map", "base", 1'000'000'000, translation(0, 0, 0), false), "");
  RigidTransform turned{Eigen::Vector3d(2, 0, 0),
                        Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))};
  EXPECT_EQ(tf.add("map", "base", 3'000'000'000, turned, false), "");
  EXPECT_EQ(tf.add("base", "camera", 0, translation(0, 0, 1), true), "");
  const auto t = tf.lookup("map", "camera", 2'000'000'000, 0);
  ASSERT_TRUE(t);
  EXPECT_NEAR(t->translation.x(), 1.0, 1e-12);
  EXPECT_NEAR(t->translation.z(), 1.0, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(t->rotation).angle(), M_PI / 4, 1e-12);
  // The inverse direction.
  const auto back = tf.lookup("camera", "map", 2'000'000'000, 0);
  ASSERT_TRUE(back);
  EXPECT_NEAR((*back * *t).translation.norm(), 0.0, 1e-12);
  // Exact samples come back bit for bit.
  EXPECT_EQ(tf.lookup("map", "base", 3'000'000'000, 0)->translation, turned.translation);
}

TEST(TransformBuffer, SaysWhyALookupFails) {
  TransformBuffer tf;
  tf.add("map", "camera", 1'000'000'000, translation(0, 0, 0), false);
  tf.add("map", "camera", 2'000'000'000, translation(1, 0, 0), false);
  std::string problem;
  EXPECT_FALSE(tf.lookup("map", "camera", 2'500'000'000, 0, &problem));
  EXPECT_NE(problem.find("known only from 1.000000000 to 2.000000000 s"), std::string::npos) << problem;
  EXPECT_TRUE(tf.lookup("map", "camera", 2'500'000'000, 600'000'000));  // within the tolerance
  EXPECT_FALSE(tf.lookup("map", "kinect", 1'000'000'000, 0, &problem));
  EXPECT_NE(problem.find("frame 'kinect' is in no transform"), std::string::npos) << problem;
  tf.add("odom", "base", 0, translation(0, 0, 0), true);
  EXPECT_FALSE(tf.lookup("map", "base", 1'000'000'000, 0, &problem));
  EXPECT_NE(problem.find("not connected"), std::string::npos) << problem;
  EXPECT_NE(tf.add("base", "camera", 0, translation(0, 0, 0), true).find("two parents"), std::string::npos);
  RigidTransform bad = translation(0, 0, 0);
  bad.rotation = Eigen::Quaterniond(2, 0, 0, 0);
  EXPECT_NE(tf.add("map", "x", 0, bad, false).find("not a unit quaternion"), std::string::npos);
}

}  // namespace
}  // namespace anchoring::bag
