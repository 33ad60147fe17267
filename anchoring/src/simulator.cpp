// The robot, the local recogniser and the recording loop of the simulator.
#include "anchoring/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "anchoring/recording_writer.hpp"
#include "simulator_geometry.hpp"
#include "simulator_random.hpp"

namespace anchoring {

namespace {

using detail::Random;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr int kCategories = 9;
enum Category { kSugarPot, kMilkPot, kCoffeeJug, kMug, kDish, kFork, kKnife, kSpoon, kTableSign };

bool is_small(int c) { return c == kFork || c == kKnife || c == kSpoon; }
// Round footprints: segmentation gives such boxes an arbitrary yaw.
bool is_round(int c) { return c == kSugarPot || c == kDish; }

// Which categories an object of each category is mistaken for (rows sum to 1;
// the diagonal is unused): similar shapes and sizes, cutlery among itself.
const std::array<std::array<double, kCategories>, kCategories>& confusions() {
  //                                 sugar milk  jug   mug   dish  fork  knife spoon sign
  static const std::array<std::array<double, kCategories>, kCategories> kRows{{
      {0.00, 0.45, 0.10, 0.40, 0.00, 0.00, 0.00, 0.00, 0.05},  // sugar_pot
      {0.40, 0.00, 0.25, 0.35, 0.00, 0.00, 0.00, 0.00, 0.00},  // milk_pot
      {0.00, 0.50, 0.00, 0.20, 0.00, 0.00, 0.00, 0.00, 0.30},  // coffee_jug
      {0.45, 0.45, 0.10, 0.00, 0.00, 0.00, 0.00, 0.00, 0.00},  // mug
      {0.25, 0.00, 0.00, 0.25, 0.00, 0.00, 0.00, 0.00, 0.50},  // dish
      {0.00, 0.00, 0.00, 0.00, 0.05, 0.00, 0.50, 0.45, 0.00},  // fork
      {0.00, 0.00, 0.00, 0.00, 0.00, 0.55, 0.00, 0.40, 0.05},  // knife
      {0.00, 0.00, 0.00, 0.05, 0.00, 0.50, 0.45, 0.00, 0.00},  // spoon
      {0.00, 0.20, 0.30, 0.15, 0.35, 0.00, 0.00, 0.00, 0.00},  // table_sign
  }};
  return kRows;
}

// How the recogniser sees one track: the category it looks like and the
// persistent part of its scores (Section 5 notes: errors persist per track).
struct TrackLook {
  int apparent = 0;
  std::array<double, kCategories> logits{};
  double sigma = 0.3;       // per-frame score noise
  double yaw_offset = 0.0;  // round objects: arbitrary box yaw
  Vector3d size_scale = Vector3d::Ones();
};

TrackLook make_look(const SimulatorOptions& opt, int truth, bool artifact, Random& rng) {
  TrackLook look;
  if (artifact) {
    look.apparent = rng.integer(0, kCategories - 1);
    for (auto& l : look.logits) l = rng.normal(0.0, 0.45);
    look.logits[static_cast<std::size_t>(look.apparent)] += 0.7;
    look.sigma = 0.4;
    return look;
  }
  const bool small = is_small(truth);
  const auto& rows = confusions();
  look.apparent = rng.bernoulli(small ? opt.small_accuracy : opt.other_accuracy)
                      ? truth
                      : rng.choose(std::vector<double>(rows[static_cast<std::size_t>(truth)].begin(),
                                                       rows[static_cast<std::size_t>(truth)].end()));
  const auto a = static_cast<std::size_t>(look.apparent);
  const double max_w = *std::max_element(rows[a].begin(), rows[a].end());
  for (std::size_t j = 0; j < kCategories; ++j) {
    look.logits[j] = rng.normal(0.0, 0.35);
    if (j != a) look.logits[j] += 3.0 * rows[a][j] / max_w * rng.uniform(0.6, 1.0);
  }
  if (look.apparent != truth) look.logits[static_cast<std::size_t>(truth)] += 0.5;
  double second = -1e9;
  for (std::size_t j = 0; j < kCategories; ++j) {
    if (j != a) second = std::max(second, look.logits[j]);
  }
  const double margin = std::max(0.15, rng.normal(small ? 0.55 : 1.7, 0.15));
  look.logits[a] = second + margin;
  look.sigma = 0.3;
  if (is_round(truth)) look.yaw_offset = rng.uniform(-M_PI, M_PI);
  for (int i = 0; i < 3; ++i) look.size_scale[i] = 1.0 + rng.normal(0.0, 0.5 * opt.size_noise);
  return look;
}

std::vector<double> confidences(const TrackLook& look, Random& rng) {
  std::array<double, kCategories> l{};
  double mx = -1e9;
  for (std::size_t j = 0; j < kCategories; ++j) {
    l[j] = look.logits[j] + rng.normal(0.0, look.sigma);
    mx = std::max(mx, l[j]);
  }
  double sum = 0.0;
  for (auto& x : l) {
    x = std::exp(x - mx);
    sum += x;
  }
  std::vector<double> c(kCategories);
  for (std::size_t j = 0; j < kCategories; ++j) c[j] = std::round(l[j] / sum * 1e4) / 1e4;
  return c;
}

// Rounds to a decimal step (1e-4, ...) so the file holds short numbers.
double round_to(double x, double step) {
  const double inv = std::round(1.0 / step);
  return std::round(x * inv) / inv;
}

// The robot's belief of where it is differs from the truth by a rigid motion
// in the plane: yaw about the camera's position, then a translation.
struct LocalisationError {
  Vector2d translation = Vector2d::Zero();
  double yaw = 0.0;
  Vector3d pivot = Vector3d::Zero();

  Vector3d apply(const Vector3d& p) const {
    const Eigen::Rotation2Dd r(yaw);
    const Vector2d q = r * (p.head<2>() - pivot.head<2>()) + pivot.head<2>() + translation;
    return {q.x(), q.y(), p.z()};
  }
};

struct PlannedFrame {
  double stamp = 0.0;
  CameraPose true_pose;
  LocalisationError error;
  int stop = -1;        // index of the stop, -1 while driving
  int segment = 0;      // stop k and the drive after it share segment k
  bool drive_middle = false;  // the robot looks along its way, away from the table
};

std::vector<PlannedFrame> plan_path(const SimulatorOptions& opt, const SimulatedScene& scene, int index) {
  Random rng(opt.seed, static_cast<std::uint64_t>(index), detail::kStreamPath);
  const auto& poly = scene.table.polygon;
  const Vector2d c = scene.table.center;
  const int stops = rng.integer(opt.min_stops, opt.max_stops);
  const double theta0 = rng.uniform(-M_PI, M_PI);
  struct Stop {
    double theta, standoff, height, dwell;
    LocalisationError error;
  };
  std::vector<Stop> s(static_cast<std::size_t>(stops));
  for (int k = 0; k < stops; ++k) {
    auto& st = s[static_cast<std::size_t>(k)];
    st.theta = theta0 + 2.0 * M_PI * (k + rng.uniform(-0.2, 0.2)) / stops;
    st.standoff = rng.uniform(opt.min_standoff, opt.max_standoff);
    st.height = rng.uniform(opt.min_camera_height, opt.max_camera_height);
    st.dwell = opt.dwell_time * rng.uniform(0.8, 1.2);
    const double r = opt.localization_error * std::sqrt(rng.uniform());
    const double a = rng.uniform(-M_PI, M_PI);
    st.error.translation = Vector2d(r * std::cos(a), r * std::sin(a));
    st.error.yaw = rng.uniform(-opt.localization_yaw_error, opt.localization_yaw_error);
  }
  auto base_at = [&](double theta, double standoff) {
    const Vector2d d(std::cos(theta), std::sin(theta));
    const double exit = detail::ray_exit(poly, c, d);
    return std::pair<Vector2d, Vector2d>(c + d * (exit + standoff), c + d * (0.35 * exit));
  };
  std::vector<PlannedFrame> frames;
  double t = 0.0;
  const double pan_phase = rng.uniform(0.0, 2.0 * M_PI);
  for (int k = 0; k < stops; ++k) {
    const auto& st = s[static_cast<std::size_t>(k)];
    const auto [base, target] = base_at(st.theta, st.standoff);
    const Vector3d cam(base.x(), base.y(), st.height);
    const Vector3d look = Vector3d(target.x(), target.y(), scene.table.height) - cam;
    const int n = std::max(1, static_cast<int>(std::lround(st.dwell / opt.frame_period)));
    for (int i = 0; i < n; ++i) {
      PlannedFrame f;
      f.stamp = t;
      const double pan = opt.pan_amplitude * std::sin(2.0 * M_PI * i * opt.frame_period / 8.0 + pan_phase);
      f.true_pose.position = cam;
      f.true_pose.orientation = detail::look_along(Eigen::AngleAxisd(pan, Vector3d::UnitZ()) * look);
      f.error = st.error;
      f.error.pivot = cam;
      f.stop = k;
      f.segment = k;
      frames.push_back(f);
      t += opt.frame_period;
    }
    if (k + 1 == stops) break;
    const auto& nx = s[static_cast<std::size_t>(k + 1)];
    const double radius = (base - c).norm();
    const double arc = (nx.theta - st.theta) * radius;
    const int m = std::max(4, static_cast<int>(std::lround(arc / opt.drive_speed / opt.frame_period)));
    for (int i = 1; i <= m; ++i) {
      const double u = static_cast<double>(i) / (m + 1);
      const double theta = st.theta + u * (nx.theta - st.theta);
      const auto [b, tg] = base_at(theta, st.standoff + u * (nx.standoff - st.standoff));
      const Vector3d p(b.x(), b.y(), st.height + u * (nx.height - st.height));
      const Vector3d to_table = Vector3d(tg.x(), tg.y(), scene.table.height) - p;
      const Vector3d travel = Vector3d(-std::sin(theta), std::cos(theta), -0.25).normalized();
      const double alpha = u < 0.3 ? u / 0.3 : (u > 0.7 ? (1.0 - u) / 0.3 : 1.0);
      PlannedFrame f;
      f.stamp = t;
      f.true_pose.position = p;
      f.true_pose.orientation = detail::look_along((1.0 - alpha) * to_table.normalized() + alpha * travel);
      f.error.translation = (1.0 - u) * st.error.translation + u * nx.error.translation;
      f.error.yaw = (1.0 - u) * st.error.yaw + u * nx.error.yaw;
      f.error.pivot = p;
      f.segment = k;
      f.drive_middle = i == (m + 1) / 2;
      frames.push_back(f);
      t += opt.frame_period;
    }
  }
  return frames;
}

RecordingHeader make_header(const SimulatorOptions& opt, const std::string& scene) {
  RecordingHeader h;
  h.scene = scene;
  h.categories = paper_categories();
  h.camera = opt.camera;
  return h;
}

void add_depth_noise(const SimulatorOptions& opt, features::OrganizedCloud& cloud, Random& rng) {
  const auto& k = opt.camera;
  for (auto& p : cloud.points) {
    if (!features::OrganizedCloud::is_valid(p)) continue;
    if (rng.bernoulli(opt.dropout)) {
      p = Eigen::Vector3f::Constant(std::nanf(""));
      continue;
    }
    const double z = p.z();
    const double sd = opt.depth_noise * (0.0012 + 0.0019 * (z - 0.4) * (z - 0.4));
    const double zn = z + rng.normal(0.0, sd);
    if (zn < k.min_depth || zn > k.max_depth) {
      p = Eigen::Vector3f::Constant(std::nanf(""));
      continue;
    }
    p *= static_cast<float>(zn / z);
  }
}

features::Table reported_table(const features::Table& table, const LocalisationError& e) {
  std::vector<Vector2d> poly;
  poly.reserve(table.polygon.size());
  for (const auto& v : table.polygon) {
    const Vector3d q = e.apply(Vector3d(v.x(), v.y(), table.height));
    poly.emplace_back(round_to(q.x(), 1e-4), round_to(q.y(), 1e-4));
  }
  return features::Table::from_polygon(std::move(poly), round_to(table.height, 1e-4));
}

}  // namespace

SimulatedRecording simulate_scene(const SimulatorOptions& opt, int index, const RecordingSink& sink) {
  opt.validate();
  SimulatedRecording out;
  out.scene = generate_scene(opt, index);
  out.header = make_header(opt, out.scene.name);
  const auto& scene = out.scene;
  const auto& cats = paper_categories();
  const auto& k = opt.camera;
  RecordingStatistics stats;
  stats.begin(out.header);
  auto emit = [&](const RecordingItem& item, const features::OrganizedCloud* cloud) {
    stats.add(item);
    sink(item, cloud);
  };

  Random rec_rng(opt.seed, static_cast<std::uint64_t>(index), detail::kStreamRecogniser);
  Random cloud_rng(opt.seed, static_cast<std::uint64_t>(index), detail::kStreamCloud);
  Random event_rng(opt.seed, static_cast<std::uint64_t>(index), detail::kStreamEvents);
  const auto frames = plan_path(opt, scene, index);
  const std::size_t n_obj = scene.objects.size();

  // External fluents at the start.
  {
    std::vector<int> order(n_obj);
    for (std::size_t i = 0; i < n_obj; ++i) order[i] = static_cast<int>(i);
    for (std::size_t i = n_obj; i > 1; --i) std::swap(order[i - 1], order[static_cast<std::size_t>(event_rng.integer(0, static_cast<int>(i) - 1))]);
    for (int i = 0; i < std::min<int>(opt.fluents, static_cast<int>(n_obj)); ++i) {
      const auto& o = scene.objects[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
      FluentLine f;
      f.stamp = 0.0;
      f.name = o.id;
      f.category = cats[static_cast<std::size_t>(o.category)];
      f.box = o.box;
      for (int a = 0; a < 2; ++a) f.box.center[a] = round_to(f.box.center[a] + event_rng.normal(0.0, 0.01), 1e-4);
      f.box.center.z() = round_to(f.box.center.z(), 1e-4);
      for (int a = 0; a < 3; ++a) f.box.size[a] = round_to(f.box.size[a], 1e-4);
      f.box.yaw = round_to(f.box.yaw, 1e-4);
      emit(f, nullptr);
    }
  }
  // Removals happen in the middle of drives (the robot has turned away),
  // spread over the drives after the first stop.
  std::vector<int> removal_segments;
  {
    int drives = 0;
    for (const auto& f : frames) drives += f.drive_middle;
    for (int r = 0; r < opt.removals && drives > 0; ++r) removal_segments.push_back(r * drives / std::max(1, opt.removals));
  }

  struct ObjectState {
    bool active = true;
    bool seen = false;
    std::int64_t track = -1;
    bool detected_last = false;
    TrackLook look;
  };
  std::vector<ObjectState> state(n_obj);
  struct Artifact {
    features::OrientedBox box;
    TrackLook look;
    std::int64_t track;
    int frames_left;
  };
  std::vector<Artifact> artifacts;
  std::int64_t next_track = 1;
  const double q_artifact = opt.artifact_rate / (1.0 - opt.artifact_rate);
  int drive_index = -1;
  double prev_stamp = 0.0;

  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    const auto& pf = frames[fi];
    if (pf.drive_middle) {
      ++drive_index;
      const int times = static_cast<int>(std::count(removal_segments.begin(), removal_segments.end(), drive_index));
      TruthLine removed;
      removed.stamp = round_to(0.5 * (prev_stamp + pf.stamp), 1e-3);
      for (int r = 0; r < times; ++r) {
        std::vector<int> candidates;
        for (std::size_t j = 0; j < n_obj; ++j) {
          if (state[j].active && state[j].seen && !state[j].detected_last) candidates.push_back(static_cast<int>(j));
        }
        if (candidates.empty()) break;
        const int j = candidates[static_cast<std::size_t>(event_rng.integer(0, static_cast<int>(candidates.size()) - 1))];
        state[static_cast<std::size_t>(j)].active = false;
        state[static_cast<std::size_t>(j)].track = -1;
        removed.removed.push_back(scene.objects[static_cast<std::size_t>(j)].id);
      }
      if (!removed.removed.empty()) emit(removed, nullptr);
    }
    std::vector<bool> active(n_obj);
    for (std::size_t j = 0; j < n_obj; ++j) active[j] = state[j].active;
    const DepthRender view = render_depth(scene, active, k, pf.true_pose);
    const auto& err = pf.error;

    Frame frame;
    frame.stamp = round_to(pf.stamp, 1e-3);
    frame.camera_pose.position = err.apply(pf.true_pose.position);
    frame.camera_pose.orientation = (Eigen::AngleAxisd(err.yaw, Vector3d::UnitZ()) * pf.true_pose.orientation).normalized();
    for (int a = 0; a < 3; ++a) frame.camera_pose.position[a] = round_to(frame.camera_pose.position[a], 1e-4);
    auto& qc = frame.camera_pose.orientation.coeffs();
    for (int a = 0; a < 4; ++a) qc[a] = round_to(qc[a], 1e-7);
    if (std::find(view.labels.begin(), view.labels.end(), kPixelTable) != view.labels.end()) {
      frame.table = reported_table(scene.table, err);
    }

    auto make_detection = [&](const features::OrientedBox& truth_box, const TrackLook& look, std::int64_t track,
                              const SimulatedObject* object) {
      Detection d;
      d.track_id = track;
      const Vector3d c = err.apply(truth_box.center);
      d.box.center = Vector3d(c.x() + rec_rng.normal(0.0, opt.position_noise), c.y() + rec_rng.normal(0.0, opt.position_noise),
                              c.z() + rec_rng.normal(0.0, 0.5 * opt.position_noise));
      for (int a = 0; a < 3; ++a) {
        d.box.center[a] = round_to(d.box.center[a], 1e-4);
        d.box.size[a] = round_to(std::max(0.005, truth_box.size[a] * look.size_scale[a] * (1.0 + rec_rng.normal(0.0, opt.size_noise))), 1e-4);
      }
      d.box.yaw = round_to(detail::wrap_angle(truth_box.yaw + err.yaw + look.yaw_offset + rec_rng.normal(0.0, 0.05)), 1e-4);
      d.confidences = confidences(look, rec_rng);
      DetectionTruth t;
      if (object) {
        t.object = object->id;
        t.category = cats[static_cast<std::size_t>(object->category)];
      }
      d.truth = t;
      return d;
    };

    int new_tracks = 0;
    for (std::size_t j = 0; j < n_obj; ++j) {
      auto& st = state[j];
      st.detected_last = false;
      if (!st.active) continue;
      const auto& obj = scene.objects[j];
      const bool center_in = in_frustum(k, pf.true_pose.to_camera(obj.box.center));
      int corners_in = 0;
      for (const auto& cn : obj.box.corners()) corners_in += in_frustum(k, pf.true_pose.to_camera(cn));
      const int full = view.full_pixels[j], vis = view.visible_pixels[j];
      const double frac = full > 0 ? static_cast<double>(vis) / full : 0.0;
      const bool tracked = st.track >= 0;
      const bool keep = tracked && center_in && corners_in >= 3 && frac >= opt.keep_visible_fraction && vis >= opt.min_visible_pixels;
      const bool start = center_in && corners_in >= 6 && frac >= opt.min_visible_fraction && vis >= opt.min_visible_pixels;
      if (keep) {
        if (rec_rng.bernoulli(opt.miss_probability)) continue;  // a missed frame does not break the track
      } else if (start && !tracked) {
        st.track = next_track++;
        st.look = make_look(opt, obj.category, false, rec_rng);
        ++new_tracks;
      } else {
        st.track = -1;
        continue;
      }
      st.seen = true;
      st.detected_last = true;
      frame.detections.push_back(make_detection(obj.box, st.look, st.track, &obj));
      out.max_position_error = std::max(out.max_position_error, (frame.detections.back().box.center - obj.box.center).norm());
    }
    // Artifacts: pieces of the table, clutter on the floor, segmentation
    // fragments; spawned alongside new real tracks at the configured rate.
    for (int i = 0; i < new_tracks; ++i) {
      if (!rec_rng.bernoulli(q_artifact)) continue;
      std::vector<std::size_t> measured;
      for (std::size_t p = 0; p < view.labels.size(); p += 7) {
        if (features::OrganizedCloud::is_valid(view.cloud.points[p])) measured.push_back(p);
      }
      if (measured.empty()) continue;
      const std::size_t p = measured[static_cast<std::size_t>(rec_rng.integer(0, static_cast<int>(measured.size()) - 1))];
      const Vector3d at = pf.true_pose.to_map(view.cloud.points[p].cast<double>());
      Artifact a;
      a.box.size = Vector3d(rec_rng.uniform(0.03, 0.25), rec_rng.uniform(0.02, 0.15), rec_rng.uniform(0.01, 0.2));
      a.box.center = at + Vector3d(0, 0, a.box.size.z() / 2.0);
      a.box.yaw = rec_rng.uniform(-M_PI, M_PI);
      a.look = make_look(opt, 0, true, rec_rng);
      a.track = next_track++;
      a.frames_left = rec_rng.integer(1, 16);
      artifacts.push_back(a);
    }
    for (auto& a : artifacts) {
      if (a.frames_left-- <= 0) continue;
      frame.detections.push_back(make_detection(a.box, a.look, a.track, nullptr));
    }
    artifacts.erase(std::remove_if(artifacts.begin(), artifacts.end(), [](const Artifact& a) { return a.frames_left <= 0; }),
                    artifacts.end());

    std::optional<features::OrganizedCloud> cloud;
    if (opt.cloud_every > 0 && fi % static_cast<std::size_t>(opt.cloud_every) == 0) {
      cloud = view.cloud;
      add_depth_noise(opt, *cloud, cloud_rng);
    }
    emit(std::move(frame), cloud ? &*cloud : nullptr);
    prev_stamp = pf.stamp;
  }
  stats.end();
  out.summary = stats.summary();
  out.summary.clouds = 0;
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    if (opt.cloud_every > 0 && fi % static_cast<std::size_t>(opt.cloud_every) == 0) ++out.summary.clouds;
  }
  return out;
}

RecordingSummary simulate_dataset(const SimulatorOptions& opt, const std::filesystem::path& out,
                                  const SimulationProgress& progress) {
  opt.validate();
  RecordingSummary total;
  for (int i = 0; i < opt.scenes; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "scene_%02d", i + 1);
    RecordingWriter writer(out / name, make_header(opt, name));
    const auto rec = simulate_scene(opt, i, [&](const RecordingItem& item, const features::OrganizedCloud* cloud) {
      writer.write(item, cloud);
    });
    writer.close();
    total.merge(rec.summary);
    if (progress) progress(i + 1, opt.scenes, rec);
  }
  return total;
}

}  // namespace anchoring
