#include "features/kth_scene.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace features {
namespace {

const std::filesystem::path kFixtures = std::filesystem::path(CA_SOURCE_DIR) / "data/fixtures/kth";
const std::filesystem::path kShared = std::filesystem::path(CA_SHARED_DIR) / "data/kth-desk-scenes";

std::string message_of(const std::string& xml) {
  std::istringstream in(xml);
  try {
    parse_kth_scene(in, "bad.xml");
  } catch (const KthFormatError& e) {
    return e.what();
  }
  return "no error";
}

const char* kMinimal = R"(<?xml version="1.0"?>
<scenario><dimensions><length>1.0</length><width>0.5</width></dimensions>
<allObjects><numberOfObjects>1</numberOfObjects>
<object><name>Pen3</name><pose><x>0.1</x><y>0.2</y><z>0</z><roll>0</roll><pitch>0</pitch><yaw>0</yaw></pose>
<dimensions><length>0.14</length><width>0.02</width><height>0.01</height></dimensions></object>
</allObjects></scenario>)";

TEST(KthScene, CategoriesDropTheInstanceSuffix) {
  EXPECT_EQ(kth_category("Monitor2"), "Monitor");
  EXPECT_EQ(kth_category("Pen3"), "Pen");
  EXPECT_EQ(kth_category("Mug"), "Mug");
  EXPECT_EQ(kth_category("Lamp12"), "Lamp");
  EXPECT_EQ(kth_category("42"), "42");
}

TEST(KthScene, DeskIsThePrefixBeforeTheDate) {
  EXPECT_EQ(kth_desk_of("606-michele-24-06-13-morning.xml"), "606-michele");
  EXPECT_EQ(kth_desk_of("710-21-06-13-afternoon.xml"), "710");
  EXPECT_EQ(kth_desk_of("/some/dir/609-27-06-13-morning.xml"), "609");
  EXPECT_EQ(kth_desk_of("nodate.xml"), "nodate");
}

TEST(KthScene, CornerPoseBecomesTheBoxCentre) {
  // Corner (0.9, 0.1), yaw 90 degrees, 0.1 x 0.06 x 0.04: the length runs along +y,
  // the width along -x.
  const OrientedBox b = kth_box_from_corner(0.9, 0.1, 0.0, std::numbers::pi / 2, 0.1, 0.06, 0.04);
  EXPECT_NEAR(b.center.x(), 0.87, 1e-12);
  EXPECT_NEAR(b.center.y(), 0.15, 1e-12);
  EXPECT_NEAR(b.center.z(), 0.02, 1e-12);
  EXPECT_EQ(b.size, Eigen::Vector3d(0.1, 0.06, 0.04));
  // The corner itself is one of the box's bottom corners.
  bool found = false;
  for (const auto& c : b.corners()) found |= (c - Eigen::Vector3d(0.9, 0.1, 0.0)).norm() < 1e-12;
  EXPECT_TRUE(found);
}

TEST(KthScene, ReadsTheFixtureDirectory) {
  const auto scenes = read_kth_directory(kFixtures);
  ASSERT_EQ(scenes.size(), 3u);
  EXPECT_EQ(scenes[0].source, "900-alice-01-02-14-morning.xml");
  EXPECT_EQ(scenes[0].desk, "900-alice");
  EXPECT_EQ(scenes[2].desk, "901");
  const KthScene& s = scenes[0];
  EXPECT_DOUBLE_EQ(s.length, 1.2);
  EXPECT_DOUBLE_EQ(s.width, 0.8);
  ASSERT_EQ(s.table.polygon.size(), 4u);
  EXPECT_EQ(s.table.polygon[2], Eigen::Vector2d(1.2, 0.8));
  EXPECT_NEAR(s.table.center.x(), 0.6, 1e-12);
  EXPECT_NEAR(s.table.center.y(), 0.4, 1e-12);
  EXPECT_EQ(s.table.height, 0.0);
  ASSERT_EQ(s.objects.size(), 4u);
  EXPECT_EQ(s.objects[0].category, "Monitor");
  // Monitor: corner (0.3, 0.5, 0.05), yaw 0, 0.5 x 0.1 x 0.4.
  EXPECT_NEAR(s.objects[0].box.center.x(), 0.55, 1e-12);
  EXPECT_NEAR(s.objects[0].box.center.y(), 0.55, 1e-12);
  EXPECT_NEAR(s.objects[0].box.center.z(), 0.25, 1e-12);
  EXPECT_NEAR(s.objects[2].box.center.x(), 0.87, 1e-9);  // the mouse above
  EXPECT_NEAR(s.objects[2].box.center.y(), 0.15, 1e-9);
  const KthScene& t = scenes[1];
  ASSERT_EQ(t.objects.size(), 5u);
  EXPECT_EQ(t.objects[1].name, "Monitor2");
  EXPECT_EQ(t.objects[1].category, "Monitor");
  EXPECT_EQ(t.objects[4].category, "Pen");
}

TEST(KthScene, ParsesAScenarioFromAStream) {
  std::istringstream in(kMinimal);
  const KthScene s = parse_kth_scene(in, "x-01-01-20-morning.xml");
  EXPECT_EQ(s.desk, "x");
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].category, "Pen");
  EXPECT_NEAR(s.objects[0].box.center.x(), 0.17, 1e-12);
  EXPECT_NEAR(s.objects[0].box.center.y(), 0.21, 1e-12);
}

TEST(KthScene, TheObjectEntriesAndNotTheDeclaredCountAreAuthoritative) {
  std::string xml = kMinimal;
  xml.replace(xml.find("<numberOfObjects>1"), 18, "<numberOfObjects>2");
  std::istringstream in(xml);
  const KthScene s = parse_kth_scene(in, "x.xml");
  EXPECT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.declared_object_count, 2);
}

TEST(KthScene, MalformedXmlNamesTheFileAndLine) {
  const std::string m = message_of("<scenario>\n<dimensions>\n</scenario>");
  EXPECT_NE(m.find("bad.xml:"), std::string::npos) << m;
  EXPECT_NE(m.find("malformed XML"), std::string::npos) << m;
}

TEST(KthScene, MissingAndBadFieldsAreNamed) {
  std::string xml = kMinimal;
  const std::string no_yaw = std::string(xml).replace(xml.find("<yaw>0</yaw>"), 12, "");
  std::string m = message_of(no_yaw);
  EXPECT_NE(m.find("bad.xml"), std::string::npos) << m;
  EXPECT_NE(m.find("object 1 (Pen3)"), std::string::npos) << m;
  EXPECT_NE(m.find("pose.yaw"), std::string::npos) << m;

  const std::string bad_number = std::string(xml).replace(xml.find("<x>0.1</x>"), 10, "<x>0.1m</x>");
  m = message_of(bad_number);
  EXPECT_NE(m.find("pose.x"), std::string::npos) << m;
  EXPECT_NE(m.find("0.1m"), std::string::npos) << m;

  const std::string bad_count = std::string(xml).replace(xml.find("<numberOfObjects>1"), 18, "<numberOfObjects>1.5");
  m = message_of(bad_count);
  EXPECT_NE(m.find("numberOfObjects"), std::string::npos) << m;

  m = message_of("<scenario><allObjects/></scenario>");
  EXPECT_NE(m.find("dimensions.length"), std::string::npos) << m;
  m = message_of("<other/>");
  EXPECT_NE(m.find("scenario"), std::string::npos) << m;

  const std::string negative = std::string(xml).replace(xml.find("<length>1.0</length>"), 20, "<length>-1</length>");
  m = message_of(negative);
  EXPECT_NE(m.find("positive"), std::string::npos) << m;
}

TEST(KthScene, RejectsCoordinatesWhoseSquaresOverflowNamingTheFile) {
  const std::string xml = kMinimal;
  const std::string far = std::string(xml).replace(xml.find("<x>0.1</x>"), 10, "<x>1e308</x>");
  std::string m = message_of(far);
  EXPECT_NE(m.find("bad.xml: object 1 (Pen3): field <pose.x> is '1e308'"), std::string::npos) << m;

  const std::string wide = std::string(xml).replace(xml.find("<length>1.0</length>"), 20, "<length>1e200</length>");
  m = message_of(wide);
  EXPECT_NE(m.find("bad.xml: field <dimensions.length> is '1e200'"), std::string::npos) << m;

  const std::string huge_box =
      std::string(xml).replace(xml.find("<height>0.01</height>"), 21, "<height>-1e300</height>");
  m = message_of(huge_box);
  EXPECT_NE(m.find("dimensions.height"), std::string::npos) << m;

  // The bound itself is accepted.
  const std::string at_bound = std::string(xml).replace(xml.find("<x>0.1</x>"), 10, "<x>-1e6</x>");
  EXPECT_EQ(message_of(at_bound), "no error");
}

TEST(KthScene, MissingFileAndEmptyDirectoryThrow) {
  EXPECT_THROW(read_kth_scene(kFixtures / "does-not-exist.xml"), KthFormatError);
  EXPECT_THROW(read_kth_directory(kFixtures / "no-such-dir"), KthFormatError);
}

// The pose convention, checked on the real data: with corner poses far more
// boxes lie inside the table than with centre poses (docs/features/kth-desk-scenes.md).
TEST(KthScene, RealScenesFitTheCornerReadingOfThePose) {
  if (!std::filesystem::exists(kShared)) GTEST_SKIP() << "shared KTH data not present at " << kShared;
  const auto scenes = read_kth_directory(kShared);
  ASSERT_EQ(scenes.size(), 42u);
  std::set<std::string> desks;
  int objects = 0;
  int inside_corner = 0;
  int inside_centre = 0;
  for (const auto& s : scenes) {
    desks.insert(s.desk);
    for (const auto& o : s.objects) {
      ++objects;
      auto inside = [&](const OrientedBox& b) {
        for (const auto& c : b.corners()) {
          if (c.x() < -1e-9 || c.y() < -1e-9 || c.x() > s.length + 1e-9 || c.y() > s.width + 1e-9) return false;
        }
        return true;
      };
      inside_corner += inside(o.box);
      OrientedBox centred = o.box;  // the same numbers read as the centre
      const double cy = std::cos(o.box.yaw);
      const double sy = std::sin(o.box.yaw);
      const double hl = 0.5 * o.box.size.x();
      const double hw = 0.5 * o.box.size.y();
      centred.center.x() -= cy * hl - sy * hw;
      centred.center.y() -= sy * hl + cy * hw;
      inside_centre += inside(centred);
    }
  }
  EXPECT_EQ(desks.size(), 6u);
  EXPECT_EQ(objects, 225);
  EXPECT_EQ(inside_corner, 188);
  EXPECT_EQ(inside_centre, 153);
}

}  // namespace
}  // namespace features
