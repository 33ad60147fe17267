#include <unistd.h>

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
  const double bound = o.localization_error + o.localization_yaw_error * (o.camera.max_depth + 0.5) + 5 * o.position_noise;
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
      if (inside_polygon(info.scene.table.polygon, p.head<2>()) || distance_to_edges(info.scene.table.polygon, p.head<2>()) < 0.05) {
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
      for (const auto& obj : info.scene.objects) known |= obj.id == fl->name && paper_categories()[static_cast<std::size_t>(obj.category)] == fl->category;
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
