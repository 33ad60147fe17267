// The robot, the local recogniser and the recording loop of the simulator.
#include "anchoring/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "anchoring/recording_writer.hpp"
#include "pgm/output_file.hpp"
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

// `rank_rng` draws the true category's rank (its own stream, so that the
// truth-rank bias changes nothing but the scores).
TrackLook make_look(const SimulatorOptions& opt, int truth, bool artifact, Random& rng, Random& rank_rng) {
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
  // The true category's score when the track looks like another one: with
  // probability truth_rank_bias just above the best of the other wrong
  // categories (the second choice), otherwise drawn afresh as the score of a
  // wrong category chosen uniformly (itself included). The other scores are
  // left as they are: exchanging the truth's score with another category's
  // would leave the truth's confusion-driven score on a category the apparent
  // one is not confused with, a trace of the truth that a model of the whole
  // confidence vector could learn. All draws are made for every real track,
  // from a stream of their own.
  {
    const bool favoured = rank_rng.bernoulli(opt.truth_rank_bias);
    const int slot = rank_rng.integer(0, kCategories - 2);
    const double noise = rank_rng.normal(0.0, 0.35);
    const double boost = rank_rng.uniform(0.6, 1.0);
    const double above = 0.3 + std::abs(rank_rng.normal(0.0, 0.2));
    if (look.apparent != truth) {
      const auto t = static_cast<std::size_t>(truth);
      if (favoured) {
        double best = -1e9;
        for (std::size_t j = 0; j < kCategories; ++j) {
          if (j != a && j != t) best = std::max(best, look.logits[j]);
        }
        look.logits[t] = best + above;
      } else {
        std::vector<std::size_t> wrong;
        for (std::size_t j = 0; j < kCategories; ++j) {
          if (j != a) wrong.push_back(j);
        }
        const std::size_t like = wrong[static_cast<std::size_t>(slot)];
        look.logits[t] = noise + 3.0 * rows[a][like] / max_w * boost;
      }
    }
  }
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
  int stop = -1;              // index of the stop, -1 while driving
  int segment = 0;            // stop k and the drive after it share segment k
  bool drive_middle = false;  // the robot looks along its way, away from the table
};

// Whole-table view: what must be in the frustum at a stop.
struct ViewPoints {
  std::vector<Vector3d> objects;  // every object's corners
  std::vector<Vector3d> table;    // the table top's vertices
};

ViewPoints view_points(const SimulatedScene& scene) {
  ViewPoints v;
  for (const auto& o : scene.objects) {
    for (const auto& c : o.box.corners()) v.objects.push_back(c);
  }
  for (const auto& p : scene.table.polygon) v.table.emplace_back(p.x(), p.y(), scene.table.height);
  return v;
}

// Whether every point lies in the frustum, one pixel inside the border and
// clear of the depth limits, from `position` looking along `look` panned by
// -pan, 0 and +pan.
bool all_in_view(const CameraIntrinsics& k, const Vector3d& position, const Vector3d& look, double pan,
                 const std::vector<Vector3d>& points) {
  for (const double a : {-pan, 0.0, pan}) {
    CameraPose pose;
    pose.position = position;
    pose.orientation = detail::look_along(Eigen::AngleAxisd(a, Vector3d::UnitZ()) * look);
    for (const auto& p : points) {
      const Vector3d q = pose.to_camera(p);
      if (!(q.z() > k.min_depth + 0.05 && q.z() < k.max_depth - 0.1)) return false;
      const double u = k.fx * q.x() / q.z() + k.cx, v = k.fy * q.y() / q.z() + k.cy;
      if (!(u >= 1.0 && u <= k.width - 2.0 && v >= 1.0 && v <= k.height - 2.0)) return false;
    }
  }
  return true;
}

// The direction from `position` that centres the points' spread of azimuth
// and elevation.
Vector3d centring_direction(const Vector3d& position, const std::vector<Vector3d>& points, const Vector3d& towards) {
  const double ref = std::atan2(towards.y() - position.y(), towards.x() - position.x());
  double az0 = 1e9, az1 = -1e9, el0 = 1e9, el1 = -1e9;
  for (const auto& p : points) {
    const Vector3d d = p - position;
    const double az = detail::wrap_angle(std::atan2(d.y(), d.x()) - ref);
    const double el = std::atan2(d.z(), d.head<2>().norm());
    az0 = std::min(az0, az), az1 = std::max(az1, az);
    el0 = std::min(el0, el), el1 = std::max(el1, el);
  }
  const double yaw = ref + 0.5 * (az0 + az1), pitch = 0.5 * (el0 + el1);
  return {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch)};
}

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
  // Whole-table view: each stop stands back from its drawn standoff in 5 cm
  // steps until all objects and the table top are in view (or, when the table
  // does not fit in the depth range, all objects), looking at their middle.
  const ViewPoints points = view_points(scene);
  Vector3d view_centre(c.x(), c.y(), scene.table.height);
  if (!points.objects.empty()) {
    Eigen::AlignedBox3d b;
    for (const auto& p : points.objects) b.extend(p);
    view_centre = b.center();
  }
  std::vector<Vector3d> stop_look(static_cast<std::size_t>(stops));
  for (int k = 0; k < stops && opt.whole_table_view; ++k) {
    auto& st = s[static_cast<std::size_t>(k)];
    std::vector<Vector3d> both = points.objects;
    both.insert(both.end(), points.table.begin(), points.table.end());
    bool found = false;
    for (const auto* required : std::array<const std::vector<Vector3d>*, 2>{&both, &points.objects}) {
      for (double extra = 0.0; extra <= 3.0 && !found; extra += 0.05) {
        const Vector2d b = base_at(st.theta, st.standoff + extra).first;
        const Vector3d cam(b.x(), b.y(), st.height);
        const Vector3d look = centring_direction(cam, required->empty() ? points.table : *required, view_centre);
        if (all_in_view(opt.camera, cam, look, opt.pan_amplitude, *required)) {
          st.standoff += extra;
          stop_look[static_cast<std::size_t>(k)] = look;
          found = true;
        }
      }
      if (found) break;
    }
    if (!found) {  // nothing fits: the farthest place tried, looking at the middle
      st.standoff += 3.0;
      const Vector2d b = base_at(st.theta, st.standoff).first;
      stop_look[static_cast<std::size_t>(k)] = view_centre - Vector3d(b.x(), b.y(), st.height);
    }
  }
  std::vector<PlannedFrame> frames;
  double t = 0.0;
  const double pan_phase = rng.uniform(0.0, 2.0 * M_PI);
  for (int k = 0; k < stops; ++k) {
    const auto& st = s[static_cast<std::size_t>(k)];
    const auto [base, target] = base_at(st.theta, st.standoff);
    const Vector3d cam(base.x(), base.y(), st.height);
    const Vector3d look = opt.whole_table_view ? stop_look[static_cast<std::size_t>(k)]
                                               : Vector3d(Vector3d(target.x(), target.y(), scene.table.height) - cam);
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
      const Vector3d to_table =
          opt.whole_table_view ? Vector3d(view_centre - p) : Vector3d(Vector3d(tg.x(), tg.y(), scene.table.height) - p);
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
  h.categories = simulated_categories(opt);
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
  // Confidence vectors follow the header's order: entry p is the score of
  // paper category paper_index[p].
  std::vector<std::size_t> paper_index(out.header.categories.size());
  for (std::size_t p = 0; p < paper_index.size(); ++p) {
    paper_index[p] =
        static_cast<std::size_t>(std::find(cats.begin(), cats.end(), out.header.categories[p]) - cats.begin());
  }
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
  Random rank_rng(opt.seed, static_cast<std::uint64_t>(index), detail::kStreamTruthRank);
  const auto frames = plan_path(opt, scene, index);
  const std::size_t n_obj = scene.objects.size();

  // External fluents at the start.
  {
    std::vector<int> order(n_obj);
    for (std::size_t i = 0; i < n_obj; ++i) order[i] = static_cast<int>(i);
    for (std::size_t i = n_obj; i > 1; --i)
      std::swap(order[i - 1], order[static_cast<std::size_t>(event_rng.integer(0, static_cast<int>(i) - 1))]);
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
    for (int r = 0; r < opt.removals && drives > 0; ++r)
      removal_segments.push_back(r * drives / std::max(1, opt.removals));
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
        const int j =
            candidates[static_cast<std::size_t>(event_rng.integer(0, static_cast<int>(candidates.size()) - 1))];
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
    frame.camera_pose.orientation =
        (Eigen::AngleAxisd(err.yaw, Vector3d::UnitZ()) * pf.true_pose.orientation).normalized();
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
      d.box.center =
          Vector3d(c.x() + rec_rng.normal(0.0, opt.position_noise), c.y() + rec_rng.normal(0.0, opt.position_noise),
                   c.z() + rec_rng.normal(0.0, 0.5 * opt.position_noise));
      for (int a = 0; a < 3; ++a) {
        d.box.center[a] = round_to(d.box.center[a], 1e-4);
        d.box.size[a] = round_to(
            std::max(0.005, truth_box.size[a] * look.size_scale[a] * (1.0 + rec_rng.normal(0.0, opt.size_noise))),
            1e-4);
      }
      d.box.yaw =
          round_to(detail::wrap_angle(truth_box.yaw + err.yaw + look.yaw_offset + rec_rng.normal(0.0, 0.05)), 1e-4);
      const std::vector<double> scores = confidences(look, rec_rng);
      d.confidences.resize(scores.size());
      for (std::size_t p = 0; p < scores.size(); ++p) d.confidences[p] = scores[paper_index[p]];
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
      const bool keep =
          tracked && center_in && corners_in >= 3 && frac >= opt.keep_visible_fraction && vis >= opt.min_visible_pixels;
      const bool start =
          center_in && corners_in >= 6 && frac >= opt.min_visible_fraction && vis >= opt.min_visible_pixels;
      if (keep) {
        if (rec_rng.bernoulli(opt.miss_probability)) continue;  // a missed frame does not break the track
      } else if (start && !tracked) {
        st.track = next_track++;
        st.look = make_look(opt, obj.category, false, rec_rng, rank_rng);
        out.apparent_category[st.track] = cats[static_cast<std::size_t>(st.look.apparent)];
        ++new_tracks;
      } else {
        st.track = -1;
        continue;
      }
      st.seen = true;
      st.detected_last = true;
      frame.detections.push_back(make_detection(obj.box, st.look, st.track, &obj));
      out.max_position_error =
          std::max(out.max_position_error, (frame.detections.back().box.center - obj.box.center).norm());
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
      const std::size_t p =
          measured[static_cast<std::size_t>(rec_rng.integer(0, static_cast<int>(measured.size()) - 1))];
      const Vector3d at = pf.true_pose.to_map(view.cloud.points[p].cast<double>());
      Artifact a;
      a.box.size = Vector3d(rec_rng.uniform(0.03, 0.25), rec_rng.uniform(0.02, 0.15), rec_rng.uniform(0.01, 0.2));
      a.box.center = at + Vector3d(0, 0, a.box.size.z() / 2.0);
      a.box.yaw = rec_rng.uniform(-M_PI, M_PI);
      a.look = make_look(opt, 0, true, rec_rng, rank_rng);
      a.track = next_track++;
      a.frames_left = rec_rng.integer(1, 16);
      artifacts.push_back(a);
    }
    for (auto& a : artifacts) {
      if (a.frames_left-- <= 0) continue;
      frame.detections.push_back(make_detection(a.box, a.look, a.track, nullptr));
    }
    artifacts.erase(
        std::remove_if(artifacts.begin(), artifacts.end(), [](const Artifact& a) { return a.frames_left <= 0; }),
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

namespace {

constexpr const char* kManifestFormat = "anchoring-simulation";
constexpr int kManifestVersion = 1;

std::string scene_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "scene_%02d", index + 1);
  return name;
}

nlohmann::json to_json(const SimulatorOptions& o) {
  const auto& k = o.camera;
  nlohmann::json j{
      {"scenes", o.scenes},
      {"seed", o.seed},
      {"min_place_settings", o.min_place_settings},
      {"max_place_settings", o.max_place_settings},
      {"p_dish", o.p_dish},
      {"p_fork", o.p_fork},
      {"p_knife", o.p_knife},
      {"p_spoon", o.p_spoon},
      {"p_mug", o.p_mug},
      {"p_sugar_pot", o.p_sugar_pot},
      {"p_milk_pot", o.p_milk_pot},
      {"p_coffee_jug", o.p_coffee_jug},
      {"p_table_sign", o.p_table_sign},
      {"size_variation", o.size_variation},
      {"table_shape", to_string(o.table_shape)},
      {"table_min_yaw", o.table_min_yaw},
      {"table_max_yaw", o.table_max_yaw},
      {"table_placement", to_string(o.table_placement)},
      {"table_min_center", {o.table_min_center.x(), o.table_min_center.y()}},
      {"table_max_center", {o.table_max_center.x(), o.table_max_center.y()}},
      {"table_min_distance", o.table_min_distance},
      {"table_max_distance", o.table_max_distance},
      {"min_stops", o.min_stops},
      {"max_stops", o.max_stops},
      {"dwell_time", o.dwell_time},
      {"drive_speed", o.drive_speed},
      {"min_standoff", o.min_standoff},
      {"max_standoff", o.max_standoff},
      {"min_camera_height", o.min_camera_height},
      {"max_camera_height", o.max_camera_height},
      {"pan_amplitude", o.pan_amplitude},
      {"frame_period", o.frame_period},
      {"whole_table_view", o.whole_table_view},
      {"camera",
       {{"width", k.width},
        {"height", k.height},
        {"fx", k.fx},
        {"fy", k.fy},
        {"cx", k.cx},
        {"cy", k.cy},
        {"min_depth", k.min_depth},
        {"max_depth", k.max_depth}}},
      {"cloud_every", o.cloud_every},
      {"depth_noise", o.depth_noise},
      {"dropout", o.dropout},
      {"min_visible_fraction", o.min_visible_fraction},
      {"keep_visible_fraction", o.keep_visible_fraction},
      {"min_visible_pixels", o.min_visible_pixels},
      {"miss_probability", o.miss_probability},
      {"localization_error", o.localization_error},
      {"localization_yaw_error", o.localization_yaw_error},
      {"position_noise", o.position_noise},
      {"size_noise", o.size_noise},
      {"small_accuracy", o.small_accuracy},
      {"other_accuracy", o.other_accuracy},
      {"artifact_rate", o.artifact_rate},
      {"truth_rank_bias", o.truth_rank_bias},
      {"category_order", to_string(o.category_order)},
      {"removals", o.removals},
      {"fluents", o.fluents},
  };
  // Named only when set, so that the manifests of datasets made with the
  // table setting's own object counts stay as they were.
  if (o.objects_per_table > 0) j["objects_per_table"] = o.objects_per_table;
  return j;
}

bool is_scene_directory_name(const std::string& name) {
  if (name.size() < 8 || name.rfind("scene_", 0) != 0) return false;
  return std::all_of(name.begin() + 6, name.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
}

// Why `dir` (a scene_* directory) is not one the simulator wrote; empty when it is.
std::string foreign_content_of_scene(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(dir / "recording.jsonl", ec)) return dir.string() + " has no recording.jsonl";
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name == "recording.jsonl" || pgm::is_temporary_name(name)) continue;
    if (name != "clouds" || !e.is_directory(ec) || e.is_symlink(ec))
      return e.path().string() + " was not written by the simulator";
    for (const auto& c : fs::directory_iterator(e.path())) {
      const std::string cn = c.path().filename().string();
      const bool pcd =
          cn.size() > 4 && cn.compare(cn.size() - 4, 4, ".pcd") == 0 && c.is_regular_file(ec) && !c.is_symlink(ec);
      if (!pcd && !pgm::is_temporary_name(cn)) return c.path().string() + " was not written by the simulator";
    }
  }
  return {};
}

void write_manifest(const SimulatorOptions& opt, const std::filesystem::path& out) {
  nlohmann::json scenes = nlohmann::json::array();
  for (int i = 0; i < opt.scenes; ++i) scenes.push_back(scene_name(i));
  const nlohmann::json j{{"format", kManifestFormat}, {"version", kManifestVersion},
                         {"seed", opt.seed},          {"categories", simulated_categories(opt)},
                         {"scenes", scenes},          {"options", to_json(opt)}};
  pgm::write_output_file(out / kSimulationManifest, [&](std::ostream& os) { os << j.dump(2) << '\n'; });
}

}  // namespace

void prepare_simulation_output(const std::filesystem::path& out, ExistingOutput existing) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::symlink_status(out, ec);
  if (!fs::exists(status)) {
    fs::create_directories(out, ec);
    if (ec) throw SimulationOutputError("cannot create the output directory '" + out.string() + "': " + ec.message());
    return;
  }
  if (!fs::is_directory(out, ec)) throw SimulationOutputError("the output '" + out.string() + "' is not a directory");
  if (fs::is_empty(out, ec) && !ec) return;
  if (existing == ExistingOutput::kRefuse) {
    throw SimulationOutputError("the output directory '" + out.string() +
                                "' is not empty; give an empty or new directory, or --force to replace a previous "
                                "simulator output there");
  }
  const fs::path manifest = out / kSimulationManifest;
  bool marked = false;
  if (fs::is_regular_file(manifest, ec) && !fs::is_symlink(manifest, ec)) {
    std::ifstream in(manifest);
    const auto j = nlohmann::json::parse(in, nullptr, false);
    marked = j.is_object() && j.value("format", std::string()) == kManifestFormat;
  }
  if (!marked) {
    throw SimulationOutputError("refusing to clear '" + out.string() +
                                "': it does not look like a simulator output (no " + kSimulationManifest +
                                " written by `anchoring simulate`)");
  }
  // Check everything before removing anything.
  std::vector<fs::path> scenes, temporaries;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (name == kSimulationManifest) continue;
    if (pgm::is_temporary_name(name) && e.is_regular_file(ec) && !e.is_symlink(ec)) {
      temporaries.push_back(e.path());
      continue;
    }
    if (is_scene_directory_name(name) && e.is_directory(ec) && !e.is_symlink(ec)) {
      if (const std::string why = foreign_content_of_scene(e.path()); !why.empty()) {
        throw SimulationOutputError("refusing to clear '" + out.string() + "': " + why);
      }
      scenes.push_back(e.path());
      continue;
    }
    throw SimulationOutputError("refusing to clear '" + out.string() + "': " + e.path().string() +
                                " was not written by the simulator");
  }
  for (const auto& d : scenes) fs::remove_all(d);
  for (const auto& f : temporaries) fs::remove(f);
  fs::remove(manifest);
}

RecordingSummary simulate_dataset(const SimulatorOptions& opt, const std::filesystem::path& out,
                                  const SimulationProgress& progress, ExistingOutput existing) {
  opt.validate();
  prepare_simulation_output(out, existing);
  write_manifest(opt, out);
  RecordingSummary total;
  for (int i = 0; i < opt.scenes; ++i) {
    const std::string name = scene_name(i);
    RecordingWriter writer(out / name, make_header(opt, name));
    const auto rec = simulate_scene(
        opt, i, [&](const RecordingItem& item, const features::OrganizedCloud* cloud) { writer.write(item, cloud); });
    writer.close();
    total.merge(rec.summary);
    if (progress) progress(i + 1, opt.scenes, rec);
  }
  return total;
}

}  // namespace anchoring
