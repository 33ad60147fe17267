#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "anchoring/recording_reader.hpp"
#include "anchoring/simulator.hpp"

namespace fs = std::filesystem;
using namespace anchoring;

namespace {

// Small, fast settings: 80 x 60 camera, no clouds unless a test asks.
SimulatorOptions small_options() {
  SimulatorOptions o;
  o.camera = CameraIntrinsics{80, 60, 65.625, 65.625, 39.5, 29.5, 0.5, 3.5};
  o.min_visible_pixels = 2;
  o.cloud_every = 0;
  return o;
}

struct Collected {
  std::vector<RecordingItem> items;
  std::vector<std::pair<std::size_t, features::OrganizedCloud>> clouds;  // item index, cloud
};

Collected collect(const SimulatorOptions& o, int scene, SimulatedRecording* info = nullptr) {
  Collected c;
  auto rec = simulate_scene(o, scene, [&](const RecordingItem& item, const features::OrganizedCloud* cloud) {
    if (cloud) c.clouds.emplace_back(c.items.size(), *cloud);
    c.items.push_back(item);
  });
  if (info) *info = std::move(rec);
  return c;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Distance from a map point to the surface of a box (0 on the surface).
double distance_to_box_surface(const features::OrientedBox& b, const Eigen::Vector3d& p) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const Eigen::Vector3d r = p - b.center;
  const Eigen::Vector3d q(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
  const Eigen::Vector3d h = b.size / 2;
  const Eigen::Vector3d outside = (q.cwiseAbs() - h).cwiseMax(0.0);
  if (outside.norm() > 0) return outside.norm();
  return (h - q.cwiseAbs()).minCoeff();  // inside: distance to the nearest face
}

bool inside_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x()) {
      in = !in;
    }
  }
  return in;
}

double distance_to_edges(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double best = 1e9;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}

// A camera 0.8 m outside the table's first edge midpoint, looking at the table centre.
CameraPose looking_at_table(const SimulatedScene& scene, bool away) {
  const auto& poly = scene.table.polygon;
  const Eigen::Vector2d c = scene.table.center;
  const Eigen::Vector2d m = 0.5 * (poly[0] + poly[1]);
  const Eigen::Vector2d out = (m - c).normalized();
  CameraPose pose;
  pose.position = Eigen::Vector3d(m.x() + 0.8 * out.x(), m.y() + 0.8 * out.y(), 1.2);
  Eigen::Vector3d target(c.x(), c.y(), scene.table.height);
  if (away) target = Eigen::Vector3d(pose.position.x() + out.x(), pose.position.y() + out.y(), 0.0);
  const Eigen::Vector3d z = (target - pose.position).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d r;
  r << x, z.cross(x), z;
  pose.orientation = Eigen::Quaterniond(r);
  return pose;
}

}  // namespace

TEST(Simulator, UsesThePapersNineCategories) {
  EXPECT_EQ(paper_categories(), (std::vector<std::string>{"sugar_pot", "milk_pot", "coffee_jug", "mug", "dish", "fork",
                                                          "knife", "spoon", "table_sign"}));
}

TEST(Simulator, IsDeterministicForASeed) {
  auto o = small_options();
  o.scenes = 1;
  o.cloud_every = 10;
  const fs::path base = fs::temp_directory_path() / ("simulator_test_det_" + std::to_string(::getpid()));
  fs::remove_all(base);
  simulate_dataset(o, base / "a");
  simulate_dataset(o, base / "b");
  o.seed = 2;
  simulate_dataset(o, base / "c");
  const auto a = slurp(base / "a/scene_01/recording.jsonl");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, slurp(base / "b/scene_01/recording.jsonl"));
  EXPECT_NE(a, slurp(base / "c/scene_01/recording.jsonl"));
  EXPECT_EQ(slurp(base / "a/scene_01/clouds/000000.pcd"), slurp(base / "b/scene_01/clouds/000000.pcd"));
  // What it wrote is a valid recording.
  RecordingReader r(base / "a/scene_01");
  std::int64_t frames = 0;
  while (auto it = r.next()) frames += std::holds_alternative<Frame>(*it);
  EXPECT_GT(frames, 50);
  fs::remove_all(base);
}

TEST(Simulator, StatisticsMatchTheConfiguration) {
  auto o = small_options();
  RecordingSummary total;
  for (int s = 0; s < 8; ++s) {
    SimulatedRecording info;
    collect(o, s, &info);
    total.merge(info.summary);
  }
  // Table 7, column Loc: 46 % on small objects, 91 % on the others (per track).
  EXPECT_NEAR(total.small_track_accuracy(), o.small_accuracy, 0.13) << to_text(total);
  EXPECT_NEAR(total.other_track_accuracy(), o.other_accuracy, 0.06) << to_text(total);
  EXPECT_NEAR(total.artifact_track_rate(), o.artifact_rate, 0.035) << to_text(total);
  EXPECT_GT(total.small_tracks, 40);
  EXPECT_GT(total.tracks, total.objects);  // objects are seen from several stops

  // The statistics follow the configuration rather than fixed numbers.
  o.small_accuracy = 1.0;
  o.other_accuracy = 0.5;
  o.artifact_rate = 0.0;
  RecordingSummary changed;
  for (int s = 0; s < 4; ++s) {
    SimulatedRecording info;
    collect(o, s, &info);
    changed.merge(info.summary);
  }
  EXPECT_GT(changed.small_track_accuracy(), 0.85);
  EXPECT_NEAR(changed.other_track_accuracy(), 0.5, 0.15);
  EXPECT_EQ(changed.artifact_tracks, 0);
}

TEST(Simulator, ObjectsDoNotMoveWhileReportedPositionsVaryWithinTheErrorBound) {
  auto o = small_options();
  SimulatedRecording info;
  const auto c = collect(o, 0, &info);
  std::map<std::string, features::OrientedBox> truth;
  for (const auto& obj : info.scene.objects) truth[obj.id] = obj.box;
  // Per detection: translation error + yaw error about the camera + noise.
  const double bound =
      o.localization_error + o.localization_yaw_error * (o.camera.max_depth + 0.5) + 5 * o.position_noise;
  double largest = 0.0;
  for (const auto& item : c.items) {
    const auto* f = std::get_if<Frame>(&item);
    if (!f) continue;
    for (const auto& d : f->detections) {
      if (d.truth->is_artifact()) continue;
      const auto& t = truth.at(*d.truth->object);
      const double e = (d.box.center - t.center).norm();
      largest = std::max(largest, e);
      EXPECT_LE(e, bound);
    }
  }
  EXPECT_GT(largest, 0.03);  // there is localisation error
  EXPECT_LE(info.summary.max_track_spread, 2 * bound);
  EXPECT_GT(info.summary.max_track_spread, 0.02);

  // Without localisation error and noise the reported centres are the true ones.
  o.localization_error = 0;
  o.localization_yaw_error = 0;
  o.position_noise = 0;
  const auto exact = collect(o, 0);
  for (const auto& item : exact.items) {
    if (const auto* f = std::get_if<Frame>(&item)) {
      for (const auto& d : f->detections) {
        if (!d.truth->is_artifact()) {
          EXPECT_LT((d.box.center - truth.at(*d.truth->object).center).norm(), 1e-3);
        }
      }
    }
  }
}

TEST(Simulator, TrackIdsRestartWhenAnObjectReentersView) {
  auto o = small_options();
  o.miss_probability = 0.0;
  const auto c = collect(o, 1);
  std::map<std::string, std::vector<std::pair<int, std::int64_t>>> seen;  // object -> (frame index, track id)
  std::map<std::int64_t, std::string> owner;
  int fi = 0;
  for (const auto& item : c.items) {
    const auto* f = std::get_if<Frame>(&item);
    if (!f) continue;
    for (const auto& d : f->detections) {
      ASSERT_TRUE(d.track_id);
      const std::string who = d.truth->object ? *d.truth->object : "artifact " + std::to_string(*d.track_id);
      auto [it, fresh] = owner.emplace(*d.track_id, who);
      EXPECT_EQ(it->second, who);  // one track, one object
      if (d.truth->object) seen[who].emplace_back(fi, *d.track_id);
    }
    ++fi;
  }
  int reentries = 0;
  for (const auto& [object, s] : seen) {
    for (std::size_t i = 1; i < s.size(); ++i) {
      if (s[i].second != s[i - 1].second) {
        ++reentries;
        EXPECT_GT(s[i].first, s[i - 1].first + 1) << object << ": new track without leaving view";
        EXPECT_GT(s[i].second, s[i - 1].second);
      } else {
        EXPECT_EQ(s[i].first, s[i - 1].first + 1) << object << ": a track id lasted across a gap";
      }
    }
  }
  EXPECT_GT(reentries, 3);
}

TEST(Simulator, RenderedCloudLiesOnTheVisibleBoxesTableAndFloor) {
  const auto o = small_options();
  const auto scene = generate_scene(o, 2);
  ASSERT_FALSE(scene.objects.empty());
  const auto pose = looking_at_table(scene, false);
  const auto r = render_depth(scene, {}, o.camera, pose);
  int on_objects = 0, on_table = 0;
  for (std::size_t i = 0; i < r.labels.size(); ++i) {
    const auto& pc = r.cloud.points[i];
    if (!features::OrganizedCloud::is_valid(pc)) {
      EXPECT_EQ(r.labels[i], kPixelNothing);
      continue;
    }
    const Eigen::Vector3d p = pose.to_map(pc.cast<double>());
    EXPECT_GE(pc.z(), o.camera.min_depth);
    EXPECT_LE(pc.z(), o.camera.max_depth);
    if (r.labels[i] >= 0) {
      ++on_objects;
      EXPECT_LT(distance_to_box_surface(scene.objects[static_cast<std::size_t>(r.labels[i])].box, p), 1e-4);
    } else if (r.labels[i] == kPixelTable) {
      ++on_table;
      EXPECT_NEAR(p.z(), scene.table.height, 1e-4);
      EXPECT_TRUE(inside_polygon(scene.table.polygon, p.head<2>()));
    } else {
      EXPECT_EQ(r.labels[i], kPixelFloor);
      EXPECT_NEAR(p.z(), 0.0, 1e-4);
    }
  }
  EXPECT_GT(on_objects, 10);
  EXPECT_GT(on_table, 100);
  // An object whose corners all lie outside the frustum produces no point.
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    int in = 0;
    for (const auto& c : scene.objects[j].box.corners()) in += in_frustum(o.camera, pose.to_camera(c));
    if (in == 0 && !in_frustum(o.camera, pose.to_camera(scene.objects[j].box.center))) {
      EXPECT_EQ(r.full_pixels[j], 0) << scene.objects[j].id;
    }
    EXPECT_LE(r.visible_pixels[j], r.full_pixels[j]);
  }
  // Looking away from the table: no object, no table.
  const auto away = render_depth(scene, {}, o.camera, looking_at_table(scene, true));
  for (std::size_t j = 0; j < scene.objects.size(); ++j) EXPECT_EQ(away.full_pixels[j], 0);
  EXPECT_EQ(std::count(away.labels.begin(), away.labels.end(), kPixelTable), 0);
  // An inactive (removed) object is not rendered.
  std::vector<bool> active(scene.objects.size(), false);
  const auto empty = render_depth(scene, active, o.camera, pose);
  for (const int v : empty.full_pixels) EXPECT_EQ(v, 0);
}

TEST(Simulator, WrittenCloudsAgreeWithTheSceneWithinDepthNoise) {
  auto o = small_options();
  o.cloud_every = 6;
  o.localization_error = 0;
  o.localization_yaw_error = 0;
  SimulatedRecording info;
  const auto c = collect(o, 3, &info);
  ASSERT_GT(c.clouds.size(), 5u);
  int checked = 0;
  for (const auto& [index, cloud] : c.clouds) {
    const auto& f = std::get<Frame>(c.items[index]);
    for (const auto& pc : cloud.points) {
      if (!features::OrganizedCloud::is_valid(pc)) continue;
      const Eigen::Vector3d p = f.camera_pose.to_map(pc.cast<double>());
      double d = std::abs(p.z());  // floor
      // Noise moves points along their rays, so table-edge points may fall just outside the polygon.
      if (inside_polygon(info.scene.table.polygon, p.head<2>()) ||
          distance_to_edges(info.scene.table.polygon, p.head<2>()) < 0.05) {
        d = std::min(d, std::abs(p.z() - info.scene.table.height));
      }
      for (const auto& obj : info.scene.objects) d = std::min(d, distance_to_box_surface(obj.box, p));
      EXPECT_LT(d, 0.06);  // depth noise is about 2 cm at 3 m
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(Simulator, OccludedObjectsAreNotDetected) {
  auto o = small_options();
  o.artifact_rate = 0.0;
  o.miss_probability = 0.0;
  // Every detection must have had enough of its pixels unoccluded when seen
  // from the true pose: with no localisation error the reported pose is it.
  o.localization_error = 0;
  o.localization_yaw_error = 0;
  SimulatedRecording info;
  const auto c = collect(o, 4, &info);
  std::map<std::string, std::size_t> index;
  for (std::size_t j = 0; j < info.scene.objects.size(); ++j) index[info.scene.objects[j].id] = j;
  int detections = 0;
  for (const auto& item : c.items) {
    const auto* f = std::get_if<Frame>(&item);
    if (!f) continue;
    const auto r = render_depth(info.scene, {}, o.camera, f->camera_pose);
    for (const auto& d : f->detections) {
      const auto j = index.at(*d.truth->object);
      ASSERT_GT(r.full_pixels[j], 0);
      EXPECT_GE(static_cast<double>(r.visible_pixels[j]) / r.full_pixels[j], o.keep_visible_fraction - 0.1);
      ++detections;
    }
  }
  EXPECT_GT(detections, 100);
}

TEST(Simulator, EventsRemoveObjectsUnseenAndAnnounceFluents) {
  auto o = small_options();
  o.removals = 2;
  o.fluents = 3;
  SimulatedRecording info;
  const auto c = collect(o, 0, &info);
  std::set<std::string> removed;
  int fluents = 0;
  bool frames_started = false;
  for (const auto& item : c.items) {
    if (const auto* fl = std::get_if<FluentLine>(&item)) {
      EXPECT_FALSE(frames_started);
      ++fluents;
      bool known = false;
      for (const auto& obj : info.scene.objects)
        known |= obj.id == fl->name && paper_categories()[static_cast<std::size_t>(obj.category)] == fl->category;
      EXPECT_TRUE(known) << fl->name;
    } else if (const auto* t = std::get_if<TruthLine>(&item)) {
      removed.insert(t->removed.begin(), t->removed.end());
    } else {
      frames_started = true;
      for (const auto& d : std::get<Frame>(item).detections) {
        if (d.truth->object) {
          EXPECT_EQ(removed.count(*d.truth->object), 0u) << "removed object detected";
        }
      }
    }
  }
  EXPECT_EQ(fluents, 3);
  EXPECT_EQ(removed.size(), 2u);
}

TEST(Simulator, ValidatesItsOptions) {
  auto o = small_options();
  o.small_accuracy = 1.5;
  try {
    o.validate();
    FAIL();
  } catch (const SimulatorOptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("small_accuracy"), std::string::npos);
  }
  o = small_options();
  o.scenes = 0;
  EXPECT_THROW(o.validate(), SimulatorOptionsError);
}

TEST(Simulator, DefaultScenesLookLikeThePapersTables) {
  const SimulatorOptions o;
  int objects = 0;
  for (int s = 0; s < o.scenes; ++s) {
    const auto scene = generate_scene(o, s);
    objects += static_cast<int>(scene.objects.size());
    for (const auto& obj : scene.objects) {
      EXPECT_TRUE(inside_polygon(scene.table.polygon, obj.box.center.head<2>())) << obj.id;
      EXPECT_NEAR(obj.box.center.z() - obj.box.size.z() / 2, scene.table.height, 1e-9);  // standing on the table
    }
  }
  EXPECT_NEAR(objects, 144, 30);  // Section 5.1: 144 objects in 15 scenes
}

namespace {

std::vector<const Frame*> frames_of(const Collected& c) {
  std::vector<const Frame*> f;
  for (const auto& item : c.items) {
    if (const auto* frame = std::get_if<Frame>(&item)) f.push_back(frame);
  }
  return f;
}

// The stops of a recording: runs of at least three consecutive frames with
// the same reported camera position (the robot only pans while it stands).
std::vector<std::vector<const Frame*>> stops_of(const Collected& c) {
  std::vector<std::vector<const Frame*>> stops;
  std::vector<const Frame*> run;
  auto flush = [&] {
    if (run.size() >= 3) stops.push_back(run);
    run.clear();
  };
  for (const Frame* f : frames_of(c)) {
    if (!run.empty() && (f->camera_pose.position - run.back()->camera_pose.position).norm() > 1e-9) flush();
    run.push_back(f);
  }
  flush();
  return stops;
}

int top_index(const std::vector<double>& c) {
  return static_cast<int>(std::max_element(c.begin(), c.end()) - c.begin());
}

// The second-highest entry (ties broken by the lower index).
int second_index(const std::vector<double>& c) {
  const int top = top_index(c);
  int best = -1;
  for (int j = 0; j < static_cast<int>(c.size()); ++j) {
    if (j != top && (best < 0 || c[static_cast<std::size_t>(j)] > c[static_cast<std::size_t>(best)])) best = j;
  }
  return best;
}

struct SecondChoice {
  int tracks = 0;           // tracks whose apparent category is wrong
  double best_wrong = 0.0;  // mean over them of the fraction of detections where the truth
                            // scores highest of the categories other than the apparent one
  double second = 0.0;      // the same for: the truth is second, among detections whose top-1 is wrong
  double persistent = 0.0;  // mean over them of the fraction of detections whose top-1 is the apparent category
};

SecondChoice second_choice_of_truth(const SimulatorOptions& o, int scenes) {
  struct Track {
    std::string truth;
    std::vector<std::vector<double>> confidences;
  };
  SecondChoice out;
  for (int s = 0; s < scenes; ++s) {
    SimulatedRecording info;
    const auto c = collect(o, s, &info);
    const auto& cats = info.header.categories;
    std::map<std::int64_t, Track> tracks;
    for (const Frame* f : frames_of(c)) {
      for (const auto& d : f->detections) {
        if (d.truth->is_artifact()) continue;
        auto& t = tracks[*d.track_id];
        t.truth = *d.truth->category;
        t.confidences.push_back(d.confidences);
      }
    }
    for (const auto& [id, t] : tracks) {
      const std::string& apparent = info.apparent_category.at(id);
      if (apparent == t.truth) continue;
      const auto a = static_cast<std::size_t>(std::find(cats.begin(), cats.end(), apparent) - cats.begin());
      const auto truth = static_cast<std::size_t>(std::find(cats.begin(), cats.end(), t.truth) - cats.begin());
      int best = 0, wrong_top = 0, second = 0, on_apparent = 0;
      for (const auto& cv : t.confidences) {
        bool highest = true;
        for (std::size_t j = 0; j < cv.size(); ++j) {
          if (j != a && j != truth && cv[j] >= cv[truth]) highest = false;
        }
        best += highest;
        on_apparent += static_cast<std::size_t>(top_index(cv)) == a;
        if (static_cast<std::size_t>(top_index(cv)) != truth) {
          ++wrong_top;
          second += static_cast<std::size_t>(second_index(cv)) == truth;
        }
      }
      const auto n = static_cast<double>(t.confidences.size());
      ++out.tracks;
      out.best_wrong += best / n;
      out.persistent += on_apparent / n;
      out.second += wrong_top > 0 ? static_cast<double>(second) / wrong_top : 0.0;
    }
  }
  out.best_wrong /= out.tracks;
  out.second /= out.tracks;
  out.persistent /= out.tracks;
  return out;
}

}  // namespace

TEST(Simulator, TheTruthIsSecondChoiceOfAWrongTrackAtTheChanceRateByDefault) {
  auto o = small_options();
  o.small_accuracy = 0.0;  // every track looks like another category
  o.other_accuracy = 0.0;
  o.artifact_rate = 0.0;
  EXPECT_EQ(o.truth_rank_bias, 0.0);
  const auto neutral = second_choice_of_truth(o, 12);
  ASSERT_GT(neutral.tracks, 300);
  // The truth's rank among the K - 1 = 8 wrong categories is uniform. A
  // track's rank persists, so the tracks (not the detections) are the
  // independent samples; a per-track fraction varies less than a Bernoulli
  // draw, so 4 binomial standard errors over the tracks bound the mean.
  const double chance = 1.0 / 8.0;
  const double tolerance = 4.0 * std::sqrt(chance * (1.0 - chance) / neutral.tracks);
  EXPECT_NEAR(neutral.best_wrong, chance, tolerance) << neutral.tracks << " wrong tracks";
  // Seen in the recording alone: among the detections whose top-1 is wrong,
  // the truth is the second choice at about the same rate (a little lower,
  // as the odd frame whose top-1 is not the apparent category has that one
  // second).
  EXPECT_NEAR(neutral.second, chance, tolerance);
  // Errors persist along a track, with some frame-to-frame variation.
  EXPECT_GT(neutral.persistent, 0.75);
  EXPECT_LT(neutral.persistent, 0.999);

  o.truth_rank_bias = 1.0;  // always the best of the wrong categories
  const auto favoured = second_choice_of_truth(o, 4);
  EXPECT_GT(favoured.best_wrong, 0.6);
  EXPECT_GT(favoured.second, 0.6);
  o.truth_rank_bias = 0.5;
  const auto half = second_choice_of_truth(o, 4);
  EXPECT_GT(half.best_wrong, chance + 0.15);
  EXPECT_LT(half.best_wrong, favoured.best_wrong);
}

TEST(Simulator, TheTruthRankBiasChangesOnlyTheScores) {
  auto o = small_options();
  o.small_accuracy = 0.3;
  const auto ca = collect(o, 0);
  o.truth_rank_bias = 1.0;
  const auto cb = collect(o, 0);
  const auto a = frames_of(ca), b = frames_of(cb);
  ASSERT_EQ(a.size(), b.size());
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i]->detections.size(), b[i]->detections.size());
    for (std::size_t j = 0; j < a[i]->detections.size(); ++j) {
      EXPECT_EQ(a[i]->detections[j].track_id, b[i]->detections[j].track_id);
      EXPECT_EQ(a[i]->detections[j].box.center, b[i]->detections[j].box.center);
      differ += a[i]->detections[j].confidences != b[i]->detections[j].confidences;
    }
  }
  EXPECT_GT(differ, 0);
}

TEST(Simulator, LocalisationErrorIsHeldForAStopAndDiffersBetweenStops) {
  auto o = small_options();
  o.localization_error = 0.1;
  o.localization_yaw_error = 0.0;
  o.position_noise = 0.0;
  o.artifact_rate = 0.0;
  auto stop_errors = [&](const SimulatorOptions& opt) {
    std::vector<std::vector<Eigen::Vector2d>> per_scene;  // per scene: the error of each stop
    for (int s = 0; s < 8; ++s) {
      SimulatedRecording info;
      const auto c = collect(opt, s, &info);
      std::map<std::string, Eigen::Vector3d> truth;
      for (const auto& obj : info.scene.objects) truth[obj.id] = obj.box.center;
      std::vector<Eigen::Vector2d> errors;
      for (const auto& stop : stops_of(c)) {
        std::optional<Eigen::Vector2d> e;
        for (const Frame* f : stop) {
          for (const auto& d : f->detections) {
            const Eigen::Vector2d di = (d.box.center - truth.at(*d.truth->object)).head<2>();
            if (!e) e = di;
            EXPECT_LT((di - *e).norm(), 1e-3) << "one error for the whole stop";
          }
        }
        if (e) errors.push_back(*e);
      }
      per_scene.push_back(errors);
    }
    return per_scene;
  };
  const auto errors = stop_errors(o);
  double radius_sum = 0.0, pair_sum = 0.0;
  int stops = 0, pairs = 0;
  for (const auto& scene : errors) {
    for (std::size_t i = 0; i < scene.size(); ++i) {
      EXPECT_LE(scene[i].norm(), o.localization_error + 1e-3);
      radius_sum += scene[i].norm();
      ++stops;
      for (std::size_t j = i + 1; j < scene.size(); ++j) {
        pair_sum += (scene[i] - scene[j]).norm();
        ++pairs;
      }
    }
  }
  ASSERT_GT(stops, 20);
  // Uniform in a disc of radius R: mean distance from the centre 2R/3 (sd
  // R/sqrt(18)); mean distance between two stops 128 R / (45 pi) = 0.905 R.
  const double r = o.localization_error;
  EXPECT_NEAR(radius_sum / stops, 2.0 * r / 3.0, 4.0 * r / std::sqrt(18.0 * stops));
  EXPECT_NEAR(pair_sum / pairs, 0.905 * r, 0.3 * r);

  o.localization_error = 0.0;
  for (const auto& scene : stop_errors(o)) {
    for (const auto& e : scene) EXPECT_LT(e.norm(), 1e-3);
  }
}

TEST(Simulator, TablesAreRotatedAndPlacedAsConfigured) {
  auto o = small_options();
  o.table_shape = TableShape::kRectangular;
  o.table_min_yaw = o.table_max_yaw = 0.7;
  o.table_min_center = o.table_max_center = Eigen::Vector2d(12.0, -7.0);
  for (int s = 0; s < 4; ++s) {
    const auto scene = generate_scene(o, s);
    const auto& p = scene.table.polygon;
    ASSERT_EQ(p.size(), 4u);
    EXPECT_NEAR((scene.table.center - Eigen::Vector2d(12.0, -7.0)).norm(), 0.0, 1e-9);
    EXPECT_NEAR(std::atan2(p[1].y() - p[0].y(), p[1].x() - p[0].x()), 0.7, 1e-9);
    EXPECT_NEAR((p[1] - p[0]).dot(p[2] - p[1]), 0.0, 1e-9);  // a rectangle
    EXPECT_GE(scene.objects.size(), 3u);
    for (const auto& obj : scene.objects) EXPECT_TRUE(inside_polygon(p, obj.box.center.head<2>())) << obj.id;
  }
  // The recording's table is the true one where there is no localisation error.
  o.localization_error = 0.0;
  o.localization_yaw_error = 0.0;
  SimulatedRecording info;
  const auto c = collect(o, 0, &info);
  int with_table = 0;
  for (const Frame* f : frames_of(c)) {
    if (!f->table) continue;
    ++with_table;
    ASSERT_EQ(f->table->polygon.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_LT((f->table->polygon[i] - info.scene.table.polygon[i]).norm(), 1e-3);
  }
  EXPECT_GT(with_table, 10);

  // At a distance from the origin, in varied directions.
  o.table_placement = TablePlacement::kDistance;
  o.table_min_distance = o.table_max_distance = 20.0;
  o.table_min_yaw = -3.0;
  o.table_max_yaw = 3.0;
  std::set<int> quadrants;
  for (int s = 0; s < 8; ++s) {
    const auto scene = generate_scene(o, s);
    EXPECT_NEAR(scene.table.center.norm(), 20.0, 1e-9);
    quadrants.insert((scene.table.center.x() > 0) + 2 * (scene.table.center.y() > 0));
    EXPECT_GE(scene.objects.size(), 3u);
  }
  EXPECT_GE(quadrants.size(), 2u);
}

TEST(Simulator, RoundTablesAreDiscsWithObjectsOnThem) {
  auto o = small_options();
  o.table_shape = TableShape::kRound;
  std::size_t objects = 0;
  for (int s = 0; s < 6; ++s) {
    const auto scene = generate_scene(o, s);
    const auto& p = scene.table.polygon;
    ASSERT_EQ(p.size(), 24u);
    const double r = (p[0] - scene.table.center).norm();
    EXPECT_GE(r, 0.5 - 1e-9);
    EXPECT_LE(r, 0.65 + 1e-9);
    for (const auto& v : p) EXPECT_NEAR((v - scene.table.center).norm(), r, 1e-9);
    for (const auto& obj : scene.objects) {
      EXPECT_LT((obj.box.center.head<2>() - scene.table.center).norm(), r) << obj.id;
      EXPECT_NEAR(obj.box.center.z() - obj.box.size.z() / 2, scene.table.height, 1e-9);
    }
    objects += scene.objects.size();
  }
  EXPECT_GT(objects, 6u * 4u);
}

TEST(Simulator, TheDefaultTablesAreOfMixedShapes) {
  const SimulatorOptions o;
  std::set<std::size_t> vertices;
  for (int s = 0; s < o.scenes; ++s) vertices.insert(generate_scene(o, s).table.polygon.size());
  EXPECT_GE(vertices.size(), 3u);  // rectangles and squares (4), L-shapes (6), round (24)
}

TEST(Simulator, WholeTableViewSeesEveryObjectAtEveryStop) {
  auto o = small_options();
  o.whole_table_view = true;
  o.miss_probability = 0.0;
  o.localization_error = 0.0;  // the reported camera pose is the true one
  o.localization_yaw_error = 0.0;
  struct Coverage {
    double in_frustum = 0.0;  // of (object, stop frame): all eight corners in the frustum
    double detected = 0.0;    // of (object, stop): detected in the stop
  };
  auto coverage = [](const SimulatorOptions& opt, int scenes) {
    int pairs = 0, detected = 0, frame_pairs = 0, inside = 0;
    for (int s = 0; s < scenes; ++s) {
      SimulatedRecording info;
      const auto c = collect(opt, s, &info);
      for (const auto& stop : stops_of(c)) {
        std::set<std::string> seen;
        for (const Frame* f : stop) {
          for (const auto& d : f->detections) {
            if (d.truth->object) seen.insert(*d.truth->object);
          }
          for (const auto& obj : info.scene.objects) {
            bool all = true;
            for (const auto& corner : obj.box.corners())
              all &= in_frustum(opt.camera, f->camera_pose.to_camera(corner));
            ++frame_pairs;
            inside += all;
          }
        }
        for (const auto& obj : info.scene.objects) {
          ++pairs;
          detected += seen.count(obj.id) > 0;
        }
      }
    }
    return Coverage{static_cast<double>(inside) / frame_pairs, static_cast<double>(detected) / pairs};
  };
  const auto whole = coverage(o, 6);
  EXPECT_EQ(whole.in_frustum, 1.0);  // every object at every frame of every stop
  o.whole_table_view = false;
  const auto part = coverage(o, 6);
  EXPECT_LT(part.in_frustum, 0.97);  // without it stops see only part of some tables
  // Whether an object in view is detected still depends on occlusion and
  // its size in pixels: seen from above, all but the odd one are detected at
  // every stop.
  o.whole_table_view = true;
  o.min_camera_height = 1.8;
  o.max_camera_height = 2.0;
  const auto above = coverage(o, 6);
  EXPECT_EQ(above.in_frustum, 1.0);
  EXPECT_GT(above.detected, 0.98);
}

TEST(Simulator, PermutedCategoryOrderIsConsistentEverywhere) {
  auto o = small_options();
  o.category_order = CategoryOrder::kPermuted;
  const auto cats = simulated_categories(o);
  EXPECT_NE(cats, paper_categories());
  auto sorted = cats, paper = paper_categories();
  std::sort(sorted.begin(), sorted.end());
  std::sort(paper.begin(), paper.end());
  EXPECT_EQ(sorted, paper);
  o.seed = 2;
  EXPECT_NE(simulated_categories(o), cats);  // drawn from the seed
  o.seed = 1;
  o.small_accuracy = 1.0;
  o.other_accuracy = 1.0;
  o.artifact_rate = 0.0;
  RecordingSummary total;
  for (int s = 0; s < 3; ++s) {
    SimulatedRecording info;
    const auto c = collect(o, s, &info);
    EXPECT_EQ(info.header.categories, cats);  // the same order for every scene
    total.merge(info.summary);
    int correct = 0, all = 0;
    for (const Frame* f : frames_of(c)) {
      for (const auto& d : f->detections) {
        ASSERT_EQ(d.confidences.size(), cats.size());
        correct += cats[static_cast<std::size_t>(top_index(d.confidences))] == *d.truth->category;
        ++all;
      }
    }
    EXPECT_GT(static_cast<double>(correct) / all, 0.7);  // the vectors follow the header's order
  }
  EXPECT_GT(total.small_track_accuracy(), 0.85);  // the summary reads the header's order
  EXPECT_GT(total.other_track_accuracy(), 0.95);
  // Only the order changes: the scores are those of the default order.
  auto d = o;
  d.category_order = CategoryOrder::kPaper;
  const auto ca = collect(d, 0), ce = collect(o, 0);
  const auto pa = frames_of(ca), pe = frames_of(ce);
  ASSERT_EQ(pa.size(), pe.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa[i]->detections.size(), pe[i]->detections.size());
    for (std::size_t j = 0; j < pa[i]->detections.size(); ++j) {
      for (std::size_t k = 0; k < cats.size(); ++k) {
        const auto p = static_cast<std::size_t>(
            std::find(paper_categories().begin(), paper_categories().end(), cats[k]) - paper_categories().begin());
        EXPECT_EQ(pe[i]->detections[j].confidences[k], pa[i]->detections[j].confidences[p]);
      }
    }
  }
}

TEST(Simulator, DefaultsOtherThanTheTruthRankReproduceTheDemoRecording) {
  // data/demo/recording is scene_01 of `anchoring simulate --scenes 4 --seed
  // 2024 --min-stops 2 --max-stops 3 --dwell-time 12 --width 80 --height 60
  // --cloud-every 6 --removals 1`, made before the truth-rank bias became
  // neutral: everything but the confidence vectors must be the same.
  const fs::path demo = fs::path(CA_SOURCE_DIR) / "data/demo/recording";
  if (!fs::exists(demo / "recording.jsonl")) GTEST_SKIP() << "no " << demo;
  SimulatorOptions o;
  o.scenes = 4;
  o.seed = 2024;
  o.min_stops = 2;
  o.max_stops = 3;
  o.dwell_time = 12;
  o.camera = CameraIntrinsics{80, 60, 65.625, 65.625, 39.5, 29.5, 0.5, 3.5};
  o.cloud_every = 6;
  o.removals = 1;
  const auto c = collect(o, 0);
  RecordingReader reader(demo);
  std::size_t i = 0;
  while (auto item = reader.next()) {
    ASSERT_LT(i, c.items.size());
    const auto& mine = c.items[i++];
    ASSERT_EQ(item->index(), mine.index());
    const auto* a = std::get_if<Frame>(&*item);
    if (!a) continue;
    const auto& b = std::get<Frame>(mine);
    EXPECT_EQ(a->stamp, b.stamp);
    EXPECT_LT((a->camera_pose.position - b.camera_pose.position).norm(), 1e-9);
    ASSERT_EQ(a->table.has_value(), b.table.has_value());
    if (a->table) {
      EXPECT_EQ(a->table->polygon, b.table->polygon);
    }
    ASSERT_EQ(a->detections.size(), b.detections.size()) << "frame at " << a->stamp;
    for (std::size_t j = 0; j < a->detections.size(); ++j) {
      EXPECT_EQ(a->detections[j].track_id, b.detections[j].track_id);
      EXPECT_LT((a->detections[j].box.center - b.detections[j].box.center).norm(), 1e-9);
      EXPECT_EQ(a->detections[j].truth->object, b.detections[j].truth->object);
    }
  }
  EXPECT_EQ(i, c.items.size());
}

TEST(Simulator, RefusesANonEmptyOutputAndReplacesOnlyAPreviousSimulatorOutput) {
  auto o = small_options();
  o.scenes = 2;
  o.min_stops = o.max_stops = 2;
  o.dwell_time = 2.0;
  const fs::path base = fs::temp_directory_path() / ("simulator_test_out_" + std::to_string(::getpid()));
  fs::remove_all(base);
  auto touch = [](const fs::path& p) { std::ofstream(p) << "mine\n"; };

  // A directory with someone's file: refused, with or without force, untouched.
  fs::create_directories(base / "user");
  touch(base / "user/notes.txt");
  EXPECT_THROW(simulate_dataset(o, base / "user"), SimulationOutputError);
  EXPECT_THROW(simulate_dataset(o, base / "user", {}, ExistingOutput::kReplacePrevious), SimulationOutputError);
  EXPECT_EQ(slurp(base / "user/notes.txt"), "mine\n");
  EXPECT_FALSE(fs::exists(base / "user" / kSimulationManifest));
  // Even one that looks like a scene but has no manifest.
  fs::create_directories(base / "fake/scene_01");
  touch(base / "fake/scene_01/recording.jsonl");
  EXPECT_THROW(simulate_dataset(o, base / "fake", {}, ExistingOutput::kReplacePrevious), SimulationOutputError);
  EXPECT_TRUE(fs::exists(base / "fake/scene_01/recording.jsonl"));

  // A new directory, then the same one again.
  const fs::path out = base / "sim";
  simulate_dataset(o, out);
  EXPECT_TRUE(fs::exists(out / kSimulationManifest));
  EXPECT_TRUE(fs::exists(out / "scene_02/recording.jsonl"));
  EXPECT_NE(slurp(out / kSimulationManifest).find("\"truth_rank_bias\""), std::string::npos);
  EXPECT_THROW(simulate_dataset(o, out), SimulationOutputError);
  EXPECT_TRUE(fs::exists(out / "scene_02/recording.jsonl"));
  // Forced: the previous output is replaced (fewer scenes: scene_02 goes).
  o.scenes = 1;
  o.seed = 5;
  simulate_dataset(o, out, {}, ExistingOutput::kReplacePrevious);
  EXPECT_TRUE(fs::exists(out / "scene_01/recording.jsonl"));
  EXPECT_FALSE(fs::exists(out / "scene_02"));
  EXPECT_NE(slurp(out / kSimulationManifest).find("\"seed\": 5"), std::string::npos);
  // Anything the simulator did not write blocks the replacement, and nothing is removed.
  touch(out / "scene_01/notes.txt");
  EXPECT_THROW(simulate_dataset(o, out, {}, ExistingOutput::kReplacePrevious), SimulationOutputError);
  EXPECT_TRUE(fs::exists(out / "scene_01/recording.jsonl"));
  fs::remove(out / "scene_01/notes.txt");
  touch(out / "results.csv");
  EXPECT_THROW(simulate_dataset(o, out, {}, ExistingOutput::kReplacePrevious), SimulationOutputError);
  EXPECT_TRUE(fs::exists(out / "scene_01/recording.jsonl"));
  EXPECT_TRUE(fs::exists(out / kSimulationManifest));
  fs::remove(out / "results.csv");
  simulate_dataset(o, out, {}, ExistingOutput::kReplacePrevious);
  // An empty directory is fine; a file is not a directory.
  fs::create_directories(base / "empty");
  simulate_dataset(o, base / "empty");
  touch(base / "file");
  EXPECT_THROW(simulate_dataset(o, base / "file", {}, ExistingOutput::kReplacePrevious), SimulationOutputError);
  fs::remove_all(base);
}

TEST(Simulator, ValidatesTheNewOptionsByName) {
  auto expect_field = [](const SimulatorOptions& o, const std::string& field) {
    try {
      o.validate();
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const SimulatorOptionsError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  auto o = small_options();
  o.truth_rank_bias = 1.5;
  expect_field(o, "truth_rank_bias");
  o = small_options();
  o.table_min_yaw = 1.0;
  o.table_max_yaw = 0.5;
  expect_field(o, "table_min_yaw");
  o = small_options();
  o.table_min_center = Eigen::Vector2d(3.0, 0.0);
  o.table_max_center = Eigen::Vector2d(2.0, 1.0);
  expect_field(o, "table_min_center");
  o = small_options();
  o.table_placement = TablePlacement::kDistance;
  o.table_min_distance = -1.0;
  expect_field(o, "table_min_distance");
  EXPECT_THROW(parse_table_shape("oval"), SimulatorOptionsError);
  EXPECT_EQ(parse_table_shape("round"), TableShape::kRound);
  EXPECT_EQ(parse_category_order("default"), CategoryOrder::kPaper);
  EXPECT_EQ(parse_category_order("permuted"), CategoryOrder::kPermuted);
}

namespace {

// The footprint corners of a box in the x-y plane.
std::array<Eigen::Vector2d, 4> footprint_of(const features::OrientedBox& b) {
  const Eigen::Vector2d u(std::cos(b.yaw), std::sin(b.yaw)), v(-std::sin(b.yaw), std::cos(b.yaw));
  const Eigen::Vector2d c = b.center.head<2>(), hx = u * b.size.x() / 2, hy = v * b.size.y() / 2;
  return {c - hx - hy, c + hx - hy, c + hx + hy, c - hx + hy};
}

// Whether two footprints (convex quadrilaterals) share interior points: no
// edge normal of either separates them.
bool footprints_intersect(const features::OrientedBox& a, const features::OrientedBox& b) {
  const auto pa = footprint_of(a), pb = footprint_of(b);
  for (const auto* poly : {&pa, &pb}) {
    for (std::size_t i = 0; i < 4; ++i) {
      const Eigen::Vector2d e = (*poly)[(i + 1) % 4] - (*poly)[i], n(-e.y(), e.x());
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (const auto& p : pa) amin = std::min(amin, p.dot(n)), amax = std::max(amax, p.dot(n));
      for (const auto& p : pb) bmin = std::min(bmin, p.dot(n)), bmax = std::max(bmax, p.dot(n));
      if (amax <= bmin || bmax <= amin) return false;
    }
  }
  return true;
}

// Every object on the table top (its whole footprint inside the polygon),
// standing on it, with a unique id, and no two footprints intersecting.
void expect_a_valid_table_setting(const SimulatedScene& scene) {
  std::set<std::string> ids;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& obj = scene.objects[i];
    EXPECT_TRUE(ids.insert(obj.id).second) << scene.name << ": " << obj.id << " twice";
    EXPECT_EQ(obj.id.rfind(paper_categories()[static_cast<std::size_t>(obj.category)] + "_", 0), 0u) << obj.id;
    for (const auto& q : footprint_of(obj.box)) {
      EXPECT_TRUE(inside_polygon(scene.table.polygon, q)) << scene.name << ": " << obj.id << " leaves the table";
      EXPECT_GT(distance_to_edges(scene.table.polygon, q), 0.0199) << scene.name << ": " << obj.id;
    }
    EXPECT_NEAR(obj.box.center.z() - obj.box.size.z() / 2, scene.table.height, 1e-9) << obj.id;
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_FALSE(footprints_intersect(obj.box, scene.objects[j].box))
          << scene.name << ": " << obj.id << " intersects " << scene.objects[j].id;
    }
  }
}

bool same_objects(const std::vector<SimulatedObject>& a, const std::vector<SimulatedObject>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].id != b[i].id || a[i].category != b[i].category || a[i].box.center != b[i].box.center ||
        a[i].box.size != b[i].box.size || a[i].box.yaw != b[i].box.yaw)
      return false;
  }
  return true;
}

}  // namespace

TEST(Simulator, ObjectsPerTableIsHowManyObjectsEveryTableHolds) {
  const auto base = small_options();
  for (const int n : {1, 4, 12, 25}) {  // 25 fit on the smallest of the 15 tables (0.69 m^2)
    auto o = base;
    o.objects_per_table = n;
    for (int s = 0; s < o.scenes; ++s) {
      const auto scene = generate_scene(o, s);
      EXPECT_EQ(scene.objects.size(), static_cast<std::size_t>(n)) << scene.name;
      expect_a_valid_table_setting(scene);
    }
  }
  // Crowded rectangles: 60 objects where there is room (1.3 m^2 and more).
  auto o = base;
  o.table_shape = TableShape::kRectangular;
  o.objects_per_table = 60;
  int crowded = 0;
  for (int s = 0; s < 15; ++s) {
    SimulatedScene scene;
    try {
      scene = generate_scene(o, s);
    } catch (const SimulatorOptionsError& e) {
      EXPECT_NE(std::string(e.what()).find("objects_per_table"), std::string::npos) << e.what();
      continue;
    }
    ++crowded;
    EXPECT_EQ(scene.objects.size(), 60u) << scene.name;
    expect_a_valid_table_setting(scene);
    std::set<int> categories;
    for (const auto& obj : scene.objects) categories.insert(obj.category);
    EXPECT_GE(categories.size(), 7u) << scene.name;  // dishes and jugs are few among the extra ones
  }
  EXPECT_GE(crowded, 5) << "of 15 rectangles";
}

TEST(Simulator, ObjectsPerTableKeepsTheTableSettingAndCutsOrExtendsIt) {
  const auto o = small_options();
  for (int s = 0; s < o.scenes; ++s) {
    const auto natural = generate_scene(o, s);
    ASSERT_GE(natural.objects.size(), 3u);
    const int count = static_cast<int>(natural.objects.size());
    auto with = [&](int n) {
      auto m = o;
      m.objects_per_table = n;
      return generate_scene(m, s);
    };
    // As many as the setting gives: the same scene.
    EXPECT_TRUE(same_objects(with(count).objects, natural.objects)) << natural.name;
    // Fewer: the setting's first ones.
    const auto cut = with(count - 2);
    EXPECT_TRUE(same_objects(cut.objects, {natural.objects.begin(), natural.objects.end() - 2})) << natural.name;
    // More: the setting, then the extra ones; the table itself unchanged.
    const auto more = with(count + 5);
    ASSERT_EQ(more.objects.size(), natural.objects.size() + 5);
    EXPECT_TRUE(same_objects({more.objects.begin(), more.objects.begin() + count}, natural.objects)) << natural.name;
    EXPECT_EQ(more.table.polygon, natural.table.polygon);
    EXPECT_EQ(more.table.height, natural.table.height);
  }
}

TEST(Simulator, ObjectsPerTableIsValidatedAndATableWithoutRoomIsNamed) {
  auto o = small_options();
  EXPECT_EQ(o.objects_per_table, 0);  // the default: what the table setting gives
  for (const int bad : {-1, kMaxObjectsPerTable + 1}) {
    o.objects_per_table = bad;
    try {
      o.validate();
      ADD_FAILURE() << "accepted objects_per_table = " << bad;
    } catch (const SimulatorOptionsError& e) {
      EXPECT_NE(std::string(e.what()).find("objects_per_table"), std::string::npos) << e.what();
    }
  }
  o.objects_per_table = kMaxObjectsPerTable;
  EXPECT_NO_THROW(o.validate());
  // A round table of at most 1.33 m^2 cannot hold the most.
  o.table_shape = TableShape::kRound;
  try {
    generate_scene(o, 2);
    ADD_FAILURE() << kMaxObjectsPerTable << " objects on a round table";
  } catch (const SimulatorOptionsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("objects_per_table"), std::string::npos) << what;
    EXPECT_NE(what.find("scene_03"), std::string::npos) << what;
  }
}

TEST(Simulator, ACrowdedTableIsRecordedAndNamedInTheManifestOnlyWhenSet) {
  auto o = small_options();
  o.scenes = 1;
  o.objects_per_table = 25;
  o.whole_table_view = true;
  o.min_camera_height = 1.8;
  o.max_camera_height = 2.0;
  SimulatedRecording info;
  const auto c = collect(o, 0, &info);
  ASSERT_EQ(info.scene.objects.size(), 25u);
  std::set<std::string> seen;
  for (const Frame* f : frames_of(c)) {
    for (const auto& d : f->detections) {
      if (d.truth && d.truth->object) seen.insert(*d.truth->object);
    }
  }
  std::set<std::string> ids;
  for (const auto& obj : info.scene.objects) ids.insert(obj.id);
  for (const auto& s : seen) EXPECT_TRUE(ids.count(s)) << s;
  EXPECT_GE(seen.size(), 20u);  // seen from above, nearly every object is detected

  o.min_stops = o.max_stops = 1;
  o.dwell_time = 1.0;
  const fs::path base = fs::temp_directory_path() / ("simulator_test_crowded_" + std::to_string(::getpid()));
  fs::remove_all(base);
  simulate_dataset(o, base / "set");
  EXPECT_NE(slurp(base / "set" / kSimulationManifest).find("\"objects_per_table\": 25"), std::string::npos);
  o.objects_per_table = 0;
  simulate_dataset(o, base / "unset");
  EXPECT_EQ(slurp(base / "unset" / kSimulationManifest).find("objects_per_table"), std::string::npos);
  fs::remove_all(base);
}
