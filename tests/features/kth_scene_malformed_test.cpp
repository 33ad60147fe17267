// KTH scene files that once crashed the reader, overflowed a conversion or
// let a library's exception escape: each is a KthFormatError naming the file.
#include <filesystem>
#include <sstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "features/kth_scene.hpp"

namespace features {
namespace {

std::string scene_with_count(const std::string& count) {
  return "<scenario><dimensions><length>1.6</length><width>0.8</width></dimensions>"
         "<allObjects><numberOfObjects>" +
         count + "</numberOfObjects></allObjects></scenario>";
}

void expect_error(const std::string& text, const std::string& part) {
  std::istringstream in(text);
  try {
    parse_kth_scene(in, "desk-21-06-13-morning.xml");
    ADD_FAILURE() << "no error";
  } catch (const KthFormatError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("desk-21-06-13-morning.xml", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(KthScene, RejectsAnObjectCountBeyondTheIntRange) {
  // 1e300 converted to long was undefined; in practice it became 0.
  expect_error(scene_with_count("1e300"), "numberOfObjects> must be a count");
  expect_error(scene_with_count("3000000000"), "numberOfObjects> must be a count");
  std::istringstream in(scene_with_count("5"));
  EXPECT_EQ(parse_kth_scene(in, "desk.xml").declared_object_count, 5);
}

TEST(KthScene, RejectsDeepNestingBeforeParsing) {
  // The XML parser recurses once per level: 200000 levels overflowed the stack.
  std::string text;
  for (int k = 0; k < 200000; ++k) text += "<a>";
  expect_error(text, "nest deeper than 256 levels");
  std::string shallow = "<!-- <a><a><a> --><?xml version=\"1.0\"?>";
  for (int k = 0; k < 100; ++k) shallow += "<a><b/>";
  for (int k = 0; k < 100; ++k) shallow += "</a>";
  expect_error(shallow, "missing field <scenario>");
}

TEST(KthScene, ADirectoryIsAnErrorNamingIt) {
  const auto dir = std::filesystem::temp_directory_path() / ("kth_dir_" + std::to_string(::getpid()) + ".xml");
  std::filesystem::create_directories(dir);
  try {
    read_kth_scene(dir);
    ADD_FAILURE() << "no error";
  } catch (const KthFormatError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string() + ": is a directory"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace features
