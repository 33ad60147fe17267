#include "anchoring/blackboard.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "anchoring/blackboard_store.hpp"
#include "anchoring/fluent.hpp"
#include "anchoring/fluent_listing.hpp"

extern char** environ;

namespace anchoring {
namespace {

namespace fs = std::filesystem;

const std::string kFixtures = std::string(CA_SOURCE_DIR) + "/tests/anchoring/fixtures/blackboard/";

// A fresh directory per test, removed at the end.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("bb_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

ObjectState mug(double x, double y = 0.0, double yaw = 0.0) {
  ObjectState s;
  s.category = "Mug";
  s.pose.position = {x, y, 0.75};
  s.pose.yaw = yaw;
  s.box_pose = s.pose;
  s.box_size = {0.08, 0.09, 0.1};
  return s;
}

ObjectState with_symbol(ObjectState s, const std::string& symbol) {
  s.symbol = symbol;
  return s;
}

FrameChanges frame(double t) {
  FrameChanges c;
  c.stamp = t;
  return c;
}

const Fluent* fluent_named(const std::vector<Fluent>& fs, const std::string& instance, bool open_only = false) {
  const Fluent* found = nullptr;
  for (const auto& f : fs) {
    if (f.instance == instance && (!open_only || f.is_open())) found = &f;
  }
  return found;
}

// ---------------------------------------------------------------- fluent semantics

TEST(Blackboard, DiscoverCreatesTheFourOpenFluentsOfListing1) {
  TempDir dir;
  Blackboard bb(dir.file("bb.db"));
  auto c = frame(10.0);
  c.discovered.push_back(mug(1.0));
  const auto r = bb.synchronize(c);
  ASSERT_EQ(r.discovered, std::vector<std::string>{"mug1"});
  const auto fs = bb.all_fluents();
  ASSERT_EQ(fs.size(), 4u);
  EXPECT_EQ(fs[0].class_name, "Mug");
  EXPECT_EQ(fs[0].instance, "mug1");
  EXPECT_EQ(fs[0].references("hasPose"), std::vector<std::string>{"poseMug1_0"});
  EXPECT_EQ(fs[0].references("hasBBox"), std::vector<std::string>{"bBoxMug1_0"});
  EXPECT_EQ(fs[1].instance, "poseMug1_0");
  EXPECT_EQ(fs[2].instance, "bBoxMug1_0");
  EXPECT_EQ(fs[2].references("hasPose"), std::vector<std::string>{"poseBBMug1_0"});
  EXPECT_EQ(fs[3].instance, "poseBBMug1_0");
  for (const auto& f : fs) {
    EXPECT_TRUE(f.is_open()) << f.instance;
    EXPECT_EQ(f.start_time, 10.0);
  }
  EXPECT_DOUBLE_EQ(fs[1].number_or("hasX"), 1.0);
  EXPECT_DOUBLE_EQ(fs[2].number_or("hasYSize"), 0.09);
  EXPECT_TRUE(bb.store().check().empty());
}

TEST(Blackboard, DestroyEndsFluentsAndNeverDeletesThem) {
  TempDir dir;
  Blackboard bb(dir.file("bb.db"));
  auto c = frame(1.0);
  c.discovered = {mug(1.0), mug(2.0)};
  bb.synchronize(c);
  auto move = frame(2.0);
  move.updated = {with_symbol(mug(1.5), "mug1")};
  bb.synchronize(move);
  const std::size_t before = bb.all_fluents().size();
  auto d = frame(3.0);
  d.destroyed = {"mug1"};
  const auto r = bb.synchronize(d);
  EXPECT_EQ(r.destroyed, 1);
  const auto fs = bb.all_fluents();
  EXPECT_EQ(fs.size(), before);  // nothing deleted
  for (const auto& f : bb.fluents_of("mug1")) {
    ASSERT_FALSE(f.is_open()) << f.instance;
    // revision 0 ended by the move at 2, everything else by Destroy at 3
    EXPECT_EQ(*f.finish_time, f.instance.ends_with("_0") ? 2.0 : 3.0) << f.instance;
  }
  ASSERT_EQ(bb.current_objects().size(), 1u);
  EXPECT_EQ(bb.current_objects()[0].symbol, "mug2");
  // Valid before the destruction, gone after it.
  EXPECT_EQ(bb.objects_at(2.5).size(), 2u);
  EXPECT_EQ(bb.objects_at(3.0).size(), 1u);
  // Destroying it again, or updating it, is rejected and writes nothing.
  auto again = frame(4.0);
  again.destroyed = {"mug1"};
  again.updated = {with_symbol(mug(9.0), "mug1")};
  const auto r2 = bb.synchronize(again);
  EXPECT_EQ(r2.rejected, (std::vector<std::string>{"mug1", "mug1"}));
  EXPECT_EQ(bb.all_fluents().size(), before);
  EXPECT_TRUE(bb.store().check().empty());
}

TEST(Blackboard, UpdatesOnlyPastThePositionOrAngleThreshold) {
  TempDir dir;
  Blackboard::Options o;
  o.position_threshold = 0.05;
  o.angle_threshold = 0.2;
  o.timeout = 0.0;  // disabled
  Blackboard bb(dir.file("bb.db"), o);
  auto c = frame(1.0);
  c.discovered = {mug(1.0)};
  bb.synchronize(c);

  auto small = frame(2.0);
  small.updated = {with_symbol(mug(1.04, 0.0, 0.15), "mug1")};  // 4 cm, 0.15 rad: below both
  auto r = bb.synchronize(small);
  EXPECT_EQ(r.updates_written, 0);
  EXPECT_EQ(r.updates_skipped, 1);
  EXPECT_EQ(bb.all_fluents().size(), 4u);

  // Still compared with what was written (1.0), not with the skipped 1.04.
  auto far = frame(3.0);
  far.updated = {with_symbol(mug(1.06), "mug1")};
  r = bb.synchronize(far);
  EXPECT_EQ(r.updates_written, 1);
  EXPECT_EQ(bb.all_fluents().size(), 7u);

  auto turn = frame(4.0);
  turn.updated = {with_symbol(mug(1.06, 0.0, 0.25), "mug1")};  // only the yaw, 0.25 > 0.2
  EXPECT_EQ(bb.synchronize(turn).updates_written, 1);
  // A yaw of 2 pi - 0.1 is 0.1 away from 0: below the angle threshold.
  auto wrap = frame(5.0);
  wrap.updated = {with_symbol(mug(1.06, 0.0, 0.25 + 2.0 * M_PI - 0.1), "mug1")};
  EXPECT_EQ(bb.synchronize(wrap).updates_written, 0);

  const auto fs = bb.fluents_of("mug1");
  EXPECT_EQ(fs[0].references("hasPose"), (std::vector<std::string>{"poseMug1_0", "poseMug1_1", "poseMug1_2"}));
}

TEST(Blackboard, WritesASmallChangeOnceTheTimeoutPassed) {
  TempDir dir;
  Blackboard::Options o;
  o.position_threshold = 0.05;
  o.timeout = 5.0;
  Blackboard bb(dir.file("bb.db"), o);
  auto c = frame(10.0);
  c.discovered = {mug(1.0)};
  bb.synchronize(c);
  auto early = frame(14.9);
  early.updated = {with_symbol(mug(1.01), "mug1")};
  EXPECT_EQ(bb.synchronize(early).updates_written, 0);
  // Unchanged after the timeout: nothing to write.
  auto same = frame(15.0);
  same.updated = {with_symbol(mug(1.0), "mug1")};
  EXPECT_EQ(bb.synchronize(same).updates_written, 0);
  auto late = frame(15.0);
  late.updated = {with_symbol(mug(1.01), "mug1")};
  EXPECT_EQ(bb.synchronize(late).updates_written, 1);
  // The timeout counts from the last write (15), not from the discovery.
  auto soon = frame(19.0);
  soon.updated = {with_symbol(mug(1.02), "mug1")};
  EXPECT_EQ(bb.synchronize(soon).updates_written, 0);
  ASSERT_EQ(bb.current_objects().size(), 1u);
  EXPECT_DOUBLE_EQ(bb.current_objects()[0].pose.position.x(), 1.01);
}

TEST(Blackboard, ACategoryChangeRestartsTheMainFluent) {
  TempDir dir;
  Blackboard bb(dir.file("bb.db"));
  auto c = frame(1.0);
  c.discovered = {mug(1.0)};
  bb.synchronize(c);
  auto u = frame(2.0);
  auto s = with_symbol(mug(1.0), "mug1");
  s.category = "Bowl";
  u.updated = {s};
  const auto r = bb.synchronize(u);
  EXPECT_EQ(r.categories_changed, 1);
  EXPECT_EQ(r.updates_written, 0);
  const auto fs = bb.fluents_of("mug1");
  const Fluent* old_main = &fs[0];
  EXPECT_EQ(old_main->class_name, "Mug");
  EXPECT_EQ(old_main->finish_time, 2.0);
  const Fluent* new_main = fluent_named(fs, "mug1", true);
  ASSERT_NE(new_main, nullptr);
  EXPECT_EQ(new_main->class_name, "Bowl");
  EXPECT_EQ(new_main->references("hasPose"), std::vector<std::string>{"poseMug1_0"});
  EXPECT_EQ(bb.objects_at(1.5)[0].category, "Mug");
  EXPECT_EQ(bb.objects_at(2.5)[0].category, "Bowl");
  EXPECT_TRUE(bb.store().check().empty());
}

TEST(Blackboard, RejectsAFrameBeforeTheLastOneAndWritesNothing) {
  TempDir dir;
  Blackboard bb(dir.file("bb.db"));
  auto c = frame(5.0);
  c.discovered = {mug(1.0)};
  bb.synchronize(c);
  auto back = frame(4.0);
  back.discovered = {mug(2.0)};
  EXPECT_THROW(bb.synchronize(back), BlackboardError);
  EXPECT_THROW(bb.synchronize(frame(0.0)), BlackboardError);
  EXPECT_EQ(bb.all_fluents().size(), 4u);
  // The rolled-back discovery did not use up a symbol.
  auto next = frame(6.0);
  next.discovered = {mug(2.0)};
  EXPECT_EQ(bb.synchronize(next).discovered, std::vector<std::string>{"mug2"});
}

// ---------------------------------------------------------------- Find

TEST(Blackboard, FindReturnsObjectsAnotherProgramAddedOnce) {
  TempDir dir;
  const auto path = dir.file("bb.db");
  Blackboard system(path);
  auto c = frame(1.0);
  c.discovered = {mug(1.0)};
  c.discovered[0].category = "Cup";
  system.synchronize(c);
  EXPECT_TRUE(system.find().empty());  // its own objects are not "found"

  // Another program (e.g. the plan executor) adds an object.
  Blackboard::Options other_options;
  other_options.writer = "executor";
  Blackboard other(path, other_options);
  other.add_fluents(load_listing(kFixtures + "listing1.yaml"));

  const auto found = system.find();
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].symbol, "mug1");
  EXPECT_TRUE(system.find().empty());  // reported once
  EXPECT_EQ(found[0].category, "Coffee");
}

TEST(Blackboard, FindAtStartUpReturnsEveryObjectOnTheStore) {
  TempDir dir;
  const auto path = dir.file("bb.db");
  {
    Blackboard loader(path);
    loader.add_fluents(load_listing(kFixtures + "listing1.yaml"));
  }
  Blackboard bb(path);
  const auto found = bb.find();
  ASSERT_EQ(found.size(), 1u);
  const ObjectState& s = found[0];
  EXPECT_EQ(s.symbol, "mug1");
  EXPECT_EQ(s.category, "Coffee");
  EXPECT_EQ(s.pose.position, Eigen::Vector3d(5.59, 10.30, 0.71));
  EXPECT_EQ(s.pose.yaw, -1.40);
  EXPECT_EQ(s.pose.roll, 0.0);  // not specified: 0
  EXPECT_EQ(s.box_pose.position, Eigen::Vector3d(5.59, 10.29, 0.75));
  EXPECT_EQ(s.box_size, Eigen::Vector3d(0.070, 0.094, 0.084));
  // A found object is updated like any other.
  auto u = frame(25357.284);
  u.updated = {s};
  u.updated[0].pose.position.x() += 0.5;
  EXPECT_EQ(bb.synchronize(u).updates_written, 1);
}

// ---------------------------------------------------------------- Listings 1 and 2

TEST(FluentListing, ReadsListing1OfThePaper) {
  const auto fs = load_listing(kFixtures + "listing1.yaml");
  ASSERT_EQ(fs.size(), 4u);  // the page break without "---" still separates two fluents
  EXPECT_EQ(fs[0].class_name, "Coffee");
  EXPECT_EQ(fs[0].instance, "mug1");
  EXPECT_TRUE(fs[0].is_open());
  EXPECT_EQ(fs[0].start_time, 0.0);
  ASSERT_EQ(fs[0].properties.size(), 2u);
  EXPECT_EQ(fs[0].properties[1], (FluentProperty{"hasBBox", "BBox", std::string("bBoxMug1_0")}));
  EXPECT_EQ(fs[1].instance, "poseMug1_0");
  EXPECT_EQ(fs[1].properties[3], (FluentProperty{"hasYaw", "xsd:float", -1.40}));
  EXPECT_EQ(fs[2].instance, "bBoxMug1_0");
  EXPECT_EQ(fs[2].number_or("hasZSize"), 0.084);
  EXPECT_EQ(fs[3].instance, "poseBBMug1_0");
  EXPECT_EQ(fs[3].number_or("hasY"), 10.29);
}

TEST(FluentListing, UpdatingMug1AfterOneObservationGivesListing2) {
  TempDir dir;
  Blackboard bb(dir.file("bb.db"));
  bb.add_fluents(load_listing(kFixtures + "listing1.yaml"));
  auto found = bb.find();
  ASSERT_EQ(found.size(), 1u);

  // The observation of Listing 2: a non-CAD recogniser, so the object pose
  // and the box pose coincide.
  ObjectState seen = found[0];
  seen.pose.position = {5.63, 10.24, 0.79};
  seen.pose.roll = 0.015;
  seen.pose.pitch = 0.001;
  seen.pose.yaw = 2.186;
  seen.box_pose = seen.pose;
  seen.box_size = {0.101, 0.107, 0.076};
  auto c = frame(25357.284);
  c.updated = {seen};
  const auto r = bb.synchronize(c);
  EXPECT_EQ(r.updates_written, 1);

  const auto expected = load_listing(kFixtures + "listing2.yaml");
  const auto actual = bb.all_fluents();
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(actual[i], expected[i]) << "fluent " << i << ":\n"
                                      << to_listing({actual[i]}) << "expected:\n"
                                      << to_listing({expected[i]});
  }
}

TEST(FluentListing, ExportAndImportRoundTrip) {
  TempDir dir;
  Blackboard bb(dir.file("a.db"));
  bb.add_fluents(load_listing(kFixtures + "listing1.yaml"));
  auto c = frame(3.0);
  auto s = mug(0.1234567890123, -2.5, 1.0 / 3.0);
  s.pose.roll = 1e-7;
  s.category = "Cereal Box";  // a class name that needs quoting
  c.discovered = {s};
  bb.synchronize(c);
  auto d = frame(4.0);
  d.destroyed = {"cerealbox1"};
  bb.synchronize(d);

  const auto exported = bb.all_fluents();
  const std::string text = to_listing(exported);
  save_listing(dir.file("out.yaml"), exported);
  const auto reread = load_listing(dir.file("out.yaml"));
  EXPECT_EQ(reread, exported);  // exact doubles, open/ended, property order

  Blackboard copy(dir.file("b.db"));
  copy.add_fluents(reread);
  EXPECT_EQ(copy.all_fluents(), exported);
  EXPECT_EQ(to_listing(copy.all_fluents()), text);
  EXPECT_EQ(copy.objects_at(3.5), bb.objects_at(3.5));
  EXPECT_TRUE(copy.store().check().empty());
}

TEST(FluentListing, WritesTheListingLayoutOfThePaper) {
  Fluent f;
  f.class_name = "Pose";
  f.instance = "poseMug1_1";
  f.start_time = 25357.284;
  f.properties = {{"hasX", "xsd:float", 5.63}, {"hasRoll", "xsd:float", 0.015}};
  Fluent g = f;
  g.instance = "poseMug1_0";
  g.start_time = 0.0;
  g.finish_time = 25357.284;
  EXPECT_EQ(to_listing({g, f}),
            "!Fluent\n"
            "Class_Instance: [Pose, poseMug1_0]\n"
            "StartTime: [0.0, 0.0]\n"
            "FinishTime: [25357.284, 25357.284]\n"
            "Properties:\n"
            "  - [hasX, xsd:float, 5.63]\n"
            "  - [hasRoll, xsd:float, 0.015]\n"
            "---\n"
            "!Fluent\n"
            "Class_Instance: [Pose, poseMug1_1]\n"
            "StartTime: [25357.284, 25357.284]\n"
            "FinishTime: [0.0, 0.0]\n"
            "Properties:\n"
            "  - [hasX, xsd:float, 5.63]\n"
            "  - [hasRoll, xsd:float, 0.015]\n");
}

// The error of parse_listing(text), or "" when it parses.
std::string listing_error(const std::string& text) {
  try {
    parse_listing(text, "in.yaml");
  } catch (const ListingError& e) {
    return e.what();
  }
  return "";
}

TEST(FluentListing, RejectsMalformedListingsNamingTheLine) {
  const std::string head = "!Fluent\nClass_Instance: [Pose, p]\nStartTime: [1.0, 1.0]\n";
  EXPECT_EQ(listing_error(head + "FinishTime: [0.0, 0.0]\nProperties:\n  - [hasX, xsd:float, 1]\n"), "");
  EXPECT_EQ(listing_error(head + "FinishTime: [0.0, 0.0]\nProperties:\n  - [hasX, xsd:float, abc]\n"),
            "in.yaml:6: property hasX (xsd:float) must be a finite number, found 'abc'");
  EXPECT_EQ(listing_error(head + "FinishTime: [0.0, 0.0]\nProperties:\n  - [hasX, xsd:float]\n"),
            "in.yaml:6: a property must be [name, type, value]");
  EXPECT_EQ(listing_error(head + "FinishTime: [0.5, 0.5]\n"),
            "in.yaml:1: fluent p finishes (0.5) before it starts (1.0)");
  EXPECT_EQ(listing_error(head + "FinishTime: [0.0, 2.0]\n"),
            "in.yaml:4: FinishTime has different bounds [0.0, 2.0]; only exact times are supported");
  EXPECT_EQ(listing_error(head + "FinishTime: 0\nColour: red\n"),
            "in.yaml:5: unknown key 'Colour' (expected Class_Instance, StartTime, FinishTime, Properties)");
  EXPECT_EQ(listing_error(head), "in.yaml:1: fluent p without FinishTime");
  EXPECT_EQ(listing_error("---\n!Fluent\nStartTime: 0\nFinishTime: 0\n"), "in.yaml:2: fluent without Class_Instance");
  EXPECT_EQ(listing_error(head + "FinishTime: 0\n---\n!Fluent\nClass_Instance: [Pose\n"),
            "in.yaml:7: invalid YAML: end of sequence flow not found");
  EXPECT_EQ(listing_error("!Fluent\nClass_Instance: Pose\nStartTime: 0\nFinishTime: 0\n"),
            "in.yaml:2: Class_Instance must be [Class, instance]");
  EXPECT_EQ(listing_error("- just\n- a list\n"),
            "in.yaml:1: a fluent must be a mapping with Class_Instance, StartTime, FinishTime, Properties");
}

TEST(FluentListing, RejectsAnImportWithAnUnresolvedReferenceAndWritesNothing) {
  TempDir dir;
  Blackboard bb(dir.file("bb.db"));
  auto fs = load_listing(kFixtures + "listing1.yaml");
  fs.erase(fs.begin() + 2);  // drop the BBox fluent
  try {
    bb.add_fluents(fs);
    FAIL() << "expected an error";
  } catch (const BlackboardError& e) {
    EXPECT_STREQ(e.what(), "fluent 'mug1': hasBBox refers to unknown fluent 'bBoxMug1_0'");
  }
  EXPECT_TRUE(bb.all_fluents().empty());
  // Importing the same open object twice is rejected too.
  bb.add_fluents(load_listing(kFixtures + "listing1.yaml"));
  EXPECT_THROW(bb.add_fluents(load_listing(kFixtures + "listing1.yaml")), BlackboardError);
  EXPECT_EQ(bb.all_fluents().size(), 4u);
}

// ---------------------------------------------------------------- queries

// mug1 discovered at 1, moved at 2 and 3 (x = 1, 2, 3), destroyed at 4;
// mug2 discovered at 2.5 and never moved.
void write_scenario(Blackboard& bb) {
  auto a = frame(1.0);
  a.discovered = {mug(1.0)};
  bb.synchronize(a);
  auto b = frame(2.0);
  b.updated = {with_symbol(mug(2.0), "mug1")};
  bb.synchronize(b);
  auto b2 = frame(2.5);
  b2.discovered = {mug(0.0, 1.0)};
  bb.synchronize(b2);
  auto c = frame(3.0);
  c.updated = {with_symbol(mug(3.0), "mug1"), with_symbol(mug(0.0, 1.0), "mug2")};
  bb.synchronize(c);
  auto d = frame(4.0);
  d.destroyed = {"mug1"};
  bb.synchronize(d);
}

TEST(BlackboardQueries, ObjectsValidAtATime) {
  TempDir dir;
  Blackboard bb(dir.file("bb.db"));
  write_scenario(bb);
  EXPECT_TRUE(bb.objects_at(0.5).empty());
  auto at = [&](double t) {
    std::vector<std::pair<std::string, double>> out;
    for (const auto& s : bb.objects_at(t)) out.emplace_back(s.symbol, s.pose.position.x());
    return out;
  };
  using V = std::vector<std::pair<std::string, double>>;
  EXPECT_EQ(at(1.0), (V{{"mug1", 1.0}}));
  EXPECT_EQ(at(1.99), (V{{"mug1", 1.0}}));
  EXPECT_EQ(at(2.0), (V{{"mug1", 2.0}}));
  EXPECT_EQ(at(2.7), (V{{"mug1", 2.0}, {"mug2", 0.0}}));
  EXPECT_EQ(at(3.5), (V{{"mug1", 3.0}, {"mug2", 0.0}}));
  EXPECT_EQ(at(4.0), (V{{"mug2", 0.0}}));
  EXPECT_EQ(bb.current_objects().size(), 1u);
}

TEST(BlackboardQueries, HistoryIsTheFullTrajectory) {
  TempDir dir;
  Blackboard bb(dir.file("bb.db"));
  write_scenario(bb);
  const auto h = bb.history("mug1");
  ASSERT_EQ(h.size(), 3u);
  const double xs[] = {1.0, 2.0, 3.0};
  const double starts[] = {1.0, 2.0, 3.0};
  const double finishes[] = {2.0, 3.0, 4.0};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(h[i].start, starts[i]);
    EXPECT_EQ(h[i].finish, finishes[i]);
    EXPECT_EQ(h[i].state.pose.position.x(), xs[i]);
  }
  const auto h2 = bb.history("mug2");
  ASSERT_EQ(h2.size(), 1u);
  EXPECT_EQ(h2[0].start, 2.5);
  EXPECT_FALSE(h2[0].finish);
  EXPECT_TRUE(bb.history("cup7").empty());
}

TEST(BlackboardQueries, ChangesBetweenTwoTimes) {
  TempDir dir;
  Blackboard bb(dir.file("bb.db"));
  write_scenario(bb);
  auto names = [](const std::vector<Fluent>& fs) {
    std::set<std::string> out;
    for (const auto& f : fs) out.insert(f.instance);
    return out;
  };
  using S = std::set<std::string>;
  const auto c = bb.changes(1.0, 2.0);  // (1, 2]: the move at 2
  EXPECT_EQ(names(c.started), (S{"poseMug1_1", "bBoxMug1_1", "poseBBMug1_1"}));
  EXPECT_EQ(names(c.ended), (S{"poseMug1_0", "bBoxMug1_0", "poseBBMug1_0"}));
  EXPECT_EQ(names(c.extended), (S{"mug1"}));
  const auto d = bb.changes(3.0, 10.0);  // (3, 10]: only the destruction
  EXPECT_TRUE(d.started.empty());
  EXPECT_EQ(names(d.ended), (S{"mug1", "poseMug1_2", "bBoxMug1_2", "poseBBMug1_2"}));
  const auto e = bb.changes(0.0, 2.5);
  EXPECT_EQ(e.started.size(), 4u + 3u + 4u);  // discover mug1, move, discover mug2
  EXPECT_TRUE(bb.changes(4.0, 100.0).started.empty());
}

// ---------------------------------------------------------------- store

TEST(BlackboardStore, RestartContinuesWithTheSameSymbolsAndCounters) {
  TempDir dir;
  const auto path = dir.file("bb.db");
  {
    Blackboard bb(path);
    auto c = frame(1.0);
    c.discovered = {mug(1.0), mug(2.0)};
    bb.synchronize(c);
    auto u = frame(2.0);
    u.updated = {with_symbol(mug(1.5), "mug1")};
    bb.synchronize(u);
  }
  Blackboard bb(path);
  EXPECT_EQ(bb.last_stamp(), 2.0);
  auto found = bb.find();
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].symbol, "mug1");
  EXPECT_EQ(found[0].pose.position.x(), 1.5);
  EXPECT_EQ(found[1].symbol, "mug2");
  auto c = frame(3.0);
  c.discovered = {mug(5.0)};
  c.updated = {with_symbol(mug(2.5), "mug1")};
  const auto r = bb.synchronize(c);
  EXPECT_EQ(r.discovered, std::vector<std::string>{"mug3"});  // mug1, mug2 never reused
  EXPECT_EQ(r.updates_written, 1);
  EXPECT_NE(fluent_named(bb.all_fluents(), "poseMug1_2"), nullptr);  // revision continues
  EXPECT_TRUE(bb.store().check().empty());
}

// Runs SQL on a store through its own connection (to damage or age it).
void exec_sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  const std::string message = err ? err : "";
  sqlite3_free(err);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << message;
}

TEST(BlackboardStore, CheckReportsEveryKindOfDamage) {
  TempDir dir;
  const auto path = dir.file("bb.db");
  {
    Blackboard bb(path);
    write_scenario(bb);
    EXPECT_TRUE(bb.store().check().empty());
  }
  exec_sql(path,
           // frame 2 claims one fluent more than it wrote, frame 3 one property fewer
           "UPDATE frame SET started = started + 1 WHERE id = 2;"
           "UPDATE frame SET properties = properties - 1 WHERE id = 3;"
           // a fluent of a transaction that never committed, and one (of frame 1) ended by one
           "INSERT INTO fluent(class, instance, kind, object, revision, start_time, finish_time, frame, "
           "end_frame) VALUES ('Pose', 'ghost', 4, '', -1, 1.0, NULL, 99, NULL);"
           "INSERT INTO fluent(class, instance, kind, object, revision, start_time, finish_time, frame, "
           "end_frame) VALUES ('Pose', 'ghost2', 4, '', -1, 1.0, 2.0, 1, 77);"
           // a fluent that finishes before it starts
           "UPDATE fluent SET finish_time = 0.5 WHERE instance = 'poseMug1_0';"
           // mug2's box reference dangles, and its box pose is ended without the rest
           "UPDATE property SET txt = 'bBoxMug9_0' WHERE txt = 'bBoxMug2_0';"
           "UPDATE fluent SET finish_time = 3.5 WHERE instance = 'poseBBMug2_0';");
  Blackboard::Options ro;
  ro.store.mode = BlackboardStore::Mode::kReadOnly;
  const Blackboard bb(path, ro);
  const std::vector<std::string> expected = {
      "frame 1: recorded 4/0/14 started/ended/properties, found 5/0/14",  // ghost2
      "frame 2: recorded 4/3/14 started/ended/properties, found 3/3/14",
      "frame 3: recorded 4/0/13 started/ended/properties, found 4/0/14",
      "2 fluents of uncommitted frames",
      "fluent poseMug1_0: finishes before it starts",
      "fluent mug2: hasBBox refers to unknown 'bBoxMug9_0'",
      "object mug2: half-written (open pose/box/box pose 1/1/0)",
  };
  EXPECT_EQ(bb.store().check(), expected);
}

// The schema of version 1, as stores written before version 2 have it.
constexpr const char* kVersion1Schema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL) WITHOUT ROWID;
CREATE TABLE frame(
  id INTEGER PRIMARY KEY,
  stamp REAL,
  writer TEXT NOT NULL,
  started INTEGER NOT NULL,
  ended INTEGER NOT NULL,
  properties INTEGER NOT NULL);
CREATE TABLE fluent(
  id INTEGER PRIMARY KEY,
  class TEXT NOT NULL,
  instance TEXT NOT NULL,
  kind INTEGER NOT NULL,
  object TEXT NOT NULL,
  revision INTEGER NOT NULL,
  start_time REAL NOT NULL,
  finish_time REAL,
  frame INTEGER NOT NULL,
  end_frame INTEGER);
CREATE INDEX fluent_object ON fluent(object, kind);
CREATE INDEX fluent_instance ON fluent(instance);
CREATE INDEX fluent_start ON fluent(start_time);
CREATE INDEX fluent_finish ON fluent(finish_time);
CREATE UNIQUE INDEX fluent_open_instance ON fluent(instance) WHERE finish_time IS NULL;
CREATE TABLE property(
  fluent INTEGER NOT NULL,
  ordinal INTEGER NOT NULL,
  name TEXT NOT NULL,
  type TEXT NOT NULL,
  num REAL,
  txt TEXT,
  added_time REAL NOT NULL,
  frame INTEGER NOT NULL,
  PRIMARY KEY(fluent, ordinal)) WITHOUT ROWID;
CREATE INDEX property_added ON property(added_time);
CREATE TABLE counter(prefix TEXT PRIMARY KEY, next INTEGER NOT NULL) WITHOUT ROWID;
INSERT INTO meta(key, value) VALUES ('format', 'context-anchoring-blackboard'), ('version', '1');
)sql";

std::set<std::string> index_names(const std::string& path) {
  sqlite3* db = nullptr;
  std::set<std::string> names;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) return names;
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db, "SELECT name FROM sqlite_master WHERE type = 'index' AND sql IS NOT NULL", -1, &s, nullptr);
  while (sqlite3_step(s) == SQLITE_ROW) names.insert(reinterpret_cast<const char*>(sqlite3_column_text(s, 0)));
  sqlite3_finalize(s);
  sqlite3_close(db);
  return names;
}

TEST(BlackboardStore, UpgradesAVersion1StoreWhenOpenedForWritingAndKeepsItsData) {
  TempDir dir;
  const auto source = dir.file("source.db");
  const auto old = dir.file("old.db");
  std::string listing;
  std::size_t frames = 0;
  {
    Blackboard bb(source);
    write_scenario(bb);
    listing = to_listing(bb.all_fluents());
    frames = bb.store().frames().size();
  }
  // A version 1 store holding the scenario's rows.
  exec_sql(old, kVersion1Schema);
  exec_sql(old, "ATTACH '" + source +
                    "' AS src;"
                    "INSERT INTO frame SELECT * FROM src.frame;"
                    "INSERT INTO fluent SELECT * FROM src.fluent;"
                    "INSERT INTO property SELECT * FROM src.property;"
                    "INSERT INTO counter SELECT * FROM src.counter;");
  const std::set<std::string> added = {"fluent_frame", "fluent_end_frame", "property_frame"};
  auto has_added_indexes = [&] {
    const auto names = index_names(old);
    return std::includes(names.begin(), names.end(), added.begin(), added.end());
  };
  ASSERT_FALSE(has_added_indexes());

  {  // read-only: read as it is, left at version 1
    Blackboard::Options ro;
    ro.store.mode = BlackboardStore::Mode::kReadOnly;
    const Blackboard bb(old, ro);
    EXPECT_EQ(to_listing(bb.all_fluents()), listing);
    EXPECT_TRUE(bb.store().check().empty());
  }
  EXPECT_FALSE(has_added_indexes());

  {  // writable: upgraded on open
    Blackboard bb(old);
    EXPECT_TRUE(has_added_indexes());
    EXPECT_EQ(to_listing(bb.all_fluents()), listing);
    EXPECT_EQ(bb.store().frames().size(), frames);
    EXPECT_TRUE(bb.store().check().empty());
    auto c = frame(5.0);
    c.discovered = {mug(7.0)};
    EXPECT_EQ(bb.synchronize(c).discovered, std::vector<std::string>{"mug3"});  // counters kept
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(old.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db, "SELECT value FROM meta WHERE key = 'version'", -1, &s, nullptr);
  ASSERT_EQ(sqlite3_step(s), SQLITE_ROW);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(sqlite3_column_text(s, 0))), "2");
  sqlite3_finalize(s);
  sqlite3_close(db);
  Blackboard reopened(old);  // a second open finds it current
  EXPECT_TRUE(reopened.store().check().empty());
}

TEST(BlackboardStore, RefusesAStoreOfAnotherVersion) {
  TempDir dir;
  const auto path = dir.file("bb.db");
  { Blackboard bb(path); }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE meta SET value = '99' WHERE key = 'version'", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  try {
    Blackboard bb(path);
    FAIL() << "expected a StoreError";
  } catch (const StoreError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": blackboard store version 99, this program reads versions 1 to 2");
  }
}

TEST(BlackboardStore, RefusesFilesThatAreNotStores) {
  TempDir dir;
  const auto text = dir.file("notes.txt");
  std::ofstream(text) << "this is not a database, it is a text file with enough bytes in it\n";
  try {
    Blackboard bb(text);
    FAIL() << "expected a StoreError";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find(text + ": not a blackboard store"), std::string::npos) << e.what();
  }
  const auto other = dir.file("other.db");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(other.c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "CREATE TABLE t(x)", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  EXPECT_THROW(Blackboard bb(other), StoreError);
  Blackboard::Options ro;
  ro.store.mode = BlackboardStore::Mode::kReadOnly;
  EXPECT_THROW(Blackboard bb(dir.file("missing.db"), ro), StoreError);
  EXPECT_FALSE(fs::exists(dir.file("missing.db")));
}

TEST(BlackboardStore, ReadOnlyStoreRefusesWrites) {
  TempDir dir;
  const auto path = dir.file("bb.db");
  { Blackboard bb(path); }
  Blackboard::Options ro;
  ro.store.mode = BlackboardStore::Mode::kReadOnly;
  Blackboard bb(path, ro);
  auto c = frame(1.0);
  c.discovered = {mug(1.0)};
  EXPECT_THROW(bb.synchronize(c), StoreError);
}

// ---------------------------------------------------------------- other processes

// The writer helper as a child process with its stdout on a pipe.
class Writer {
 public:
  Writer(const std::string& store, long last_frame, int objects) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    const std::string last = std::to_string(last_frame);
    const std::string n = std::to_string(objects);
    std::vector<char*> argv = {const_cast<char*>(BLACKBOARD_WRITER), const_cast<char*>(store.c_str()),
                               const_cast<char*>(last.c_str()), const_cast<char*>(n.c_str()), nullptr};
    const int rc = posix_spawn(&pid_, BLACKBOARD_WRITER, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    fd_ = fds[0];
    if (rc != 0) throw std::runtime_error("cannot start " + std::string(BLACKBOARD_WRITER));
  }
  ~Writer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    ::close(fd_);
  }
  // The next committed frame the writer reports; -1 at its end. Fails the
  // test after 30 s without progress.
  long next_commit() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    for (;;) {
      const auto nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        const long k = std::stol(buffer_.substr(0, nl));
        buffer_.erase(0, nl + 1);
        return k;
      }
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) throw std::runtime_error("writer made no progress for 30 s");
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char buf[256];
      const ssize_t got = ::read(fd_, buf, sizeof(buf));
      if (got <= 0) return -1;
      buffer_.append(buf, static_cast<std::size_t>(got));
    }
  }
  void kill_now() {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string buffer_;
};

constexpr int kObjects = 20;

// Checks a store the writer helper wrote up to frame `last` (see
// blackboard_writer_main.cpp): structure, every frame present once, the
// expected fluent count, all objects at the state of frame `last`, symbols
// mug1..mugM without gaps or reuse.
void expect_store_after_frame(const std::string& path, long last) {
  Blackboard::Options ro;
  ro.store.mode = BlackboardStore::Mode::kReadOnly;
  Blackboard bb(path, ro);
  const auto problems = bb.store().check();
  EXPECT_TRUE(problems.empty()) << problems.front();
  const auto frames = bb.store().frames();
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(last + 1));
  for (long k = 0; k <= last; ++k) EXPECT_EQ(frames[k].stamp, static_cast<double>(k) + 1.0);
  std::size_t expected_fluents = 4 * kObjects;
  long discoveries = kObjects;
  for (long k = 1; k <= last; ++k) {
    if (k % 5 == 0) {
      expected_fluents += 4 + 3 * (kObjects - 1);
      ++discoveries;
    } else {
      expected_fluents += 3 * kObjects;
    }
  }
  const auto all = bb.all_fluents();
  EXPECT_EQ(all.size(), expected_fluents);
  std::set<std::string> symbols;
  for (const auto& f : all) {
    if (f.class_name == "Mug") {
      EXPECT_TRUE(symbols.insert(f.instance).second) << f.instance;
    }
  }
  std::set<std::string> expected_symbols;
  for (long i = 1; i <= discoveries; ++i) expected_symbols.insert("mug" + std::to_string(i));
  EXPECT_EQ(symbols, expected_symbols);
  const auto now = bb.current_objects();
  ASSERT_EQ(now.size(), static_cast<std::size_t>(kObjects));
  std::set<long> slots;
  for (const auto& s : now) {
    EXPECT_EQ(s.pose.position.x(), 0.1 * static_cast<double>(last)) << s.symbol;
    EXPECT_EQ(s.box_size, Eigen::Vector3d(0.08, 0.09, 0.10));
    slots.insert(std::lround(s.pose.position.y()));
  }
  EXPECT_EQ(slots.size(), static_cast<std::size_t>(kObjects));
}

TEST(BlackboardProcesses, KillingTheWriterLosesNoCommittedFrameAndLeavesNoHalfObject) {
  TempDir dir;
  const auto path = dir.file("bb.db");
  long committed = -1;  // last frame the writer reported
  for (int kill = 0; kill < 20; ++kill) {
    Writer writer(path, 1000000, kObjects);
    // Wait for 1..4 further commits, then kill after a varied amount of work
    // (deterministic per kill), to land at different points of a transaction.
    const int wait_for = 1 + (kill * 7) % 4;
    for (int i = 0; i < wait_for; ++i) {
      const long k = writer.next_commit();
      ASSERT_GE(k, 0) << "writer ended early";
      ASSERT_EQ(k, committed + 1) << "writer did not continue after the last committed frame";
      committed = k;
    }
    volatile unsigned spin = 0;
    const unsigned rounds = (static_cast<unsigned>(kill) * 7919u) % 400000u;
    for (unsigned i = 0; i < rounds; ++i) spin = spin + i;
    writer.kill_now();
    // The store may hold frames committed after the last report, never fewer.
    Blackboard::Options ro;
    ro.store.mode = BlackboardStore::Mode::kReadOnly;
    const long on_store = std::lround(*Blackboard(path, ro).last_stamp()) - 1;
    ASSERT_GE(on_store, committed);
    committed = on_store;
    expect_store_after_frame(path, committed);
    if (HasFatalFailure()) return;
  }
}

TEST(BlackboardProcesses, AReaderInAnotherProcessAlwaysSeesWholeFrames) {
  TempDir dir;
  const auto path = dir.file("bb.db");
  Writer writer(path, 80, kObjects);
  ASSERT_EQ(writer.next_commit(), 0);
  Blackboard::Options ro;
  ro.store.mode = BlackboardStore::Mode::kReadOnly;
  Blackboard reader(path, ro);
  std::set<double> seen_frames;
  int reads = 0;
  for (long k = writer.next_commit(); k >= 0; k = writer.next_commit()) {
    // The writer is busy with frame k + 1 while these reads run.
    const auto now = reader.current_objects();
    ASSERT_EQ(now.size(), static_cast<std::size_t>(kObjects));
    for (const auto& s : now) {
      ASSERT_EQ(s.pose.position.x(), now[0].pose.position.x()) << "objects of different frames";
      ASSERT_EQ(s.box_size, Eigen::Vector3d(0.08, 0.09, 0.10));
    }
    seen_frames.insert(now[0].pose.position.x());
    const auto stamp = reader.last_stamp();
    ASSERT_TRUE(stamp);
    const auto at = reader.objects_at(*stamp);
    ASSERT_EQ(at.size(), static_cast<std::size_t>(kObjects));
    for (const auto& s : at) ASSERT_EQ(s.pose.position.x(), 0.1 * (*stamp - 1.0));
    ++reads;
  }
  EXPECT_EQ(writer.wait(), 0);
  EXPECT_EQ(reads, 80);
  EXPECT_GT(seen_frames.size(), 1u);
  expect_store_after_frame(path, 80);
}

}  // namespace
}  // namespace anchoring
