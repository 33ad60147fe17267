// Scene generation: tables of varied shape and size, place settings along
// their edges and shared items in the middle (Section 5.1: "a number of
// objects in varying table settings").
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "anchoring/simulator.hpp"
#include "features/polygon.hpp"
#include "pgm/enum_names.hpp"
#include "simulator_random.hpp"
#include "simulator_geometry.hpp"

namespace anchoring {

const std::vector<std::string>& paper_categories() {
  static const std::vector<std::string> kCategories{"sugar_pot", "milk_pot", "coffee_jug", "mug",       "dish",
                                                    "fork",      "knife",    "spoon",      "table_sign"};
  return kCategories;
}

namespace {

constexpr pgm::EnumName<TableShape> kTableShapeNames[] = {
    {TableShape::kMixed, "mixed"}, {TableShape::kRectangular, "rectangular"}, {TableShape::kRound, "round"}};

constexpr pgm::EnumName<TablePlacement> kTablePlacementNames[] = {{TablePlacement::kBox, "box"},
                                                                  {TablePlacement::kDistance, "distance"}};

constexpr pgm::EnumName<CategoryOrder> kCategoryOrderNames[] = {{CategoryOrder::kPaper, "paper"},
                                                                {CategoryOrder::kPaper, "default", pgm::kAlias},
                                                                {CategoryOrder::kPermuted, "permuted"}};

// "simulator option 'table_shape': expected mixed, rectangular or round, found 'x'".
constexpr pgm::NameMessage kOptionMessage{"simulator option '{what}': expected {names}, found '{text}'", "", " or "};

// category_order names its alias in the message.
constexpr pgm::NameMessage kCategoryOrderMessage{
    "simulator option '{what}': expected default (or paper) or permuted, found '{text}'", "", " or "};

}  // namespace

std::string to_string(TableShape shape) { return std::string(pgm::name_of(kTableShapeNames, shape, "mixed")); }

std::string to_string(TablePlacement placement) {
  return std::string(pgm::name_of(kTablePlacementNames, placement, "box"));
}

std::string to_string(CategoryOrder order) { return std::string(pgm::name_of(kCategoryOrderNames, order, "paper")); }

TableShape parse_table_shape(const std::string& text) {
  return pgm::parse_name<SimulatorOptionsError>(kTableShapeNames, text, "table_shape", kOptionMessage);
}

CategoryOrder parse_category_order(const std::string& text) {
  return pgm::parse_name<SimulatorOptionsError>(kCategoryOrderNames, text, "category_order", kCategoryOrderMessage);
}

std::vector<std::string> simulated_categories(const SimulatorOptions& options) {
  std::vector<std::string> c = paper_categories();
  if (options.category_order != CategoryOrder::kPermuted) return c;
  // Fisher-Yates from the dataset's own stream, redrawn in the unlikely case
  // of the identity so that "permuted" always changes the order.
  detail::Random rng(options.seed, 0, detail::kStreamCategories);
  do {
    for (std::size_t i = c.size(); i > 1; --i) {
      std::swap(c[i - 1], c[static_cast<std::size_t>(rng.integer(0, static_cast<int>(i) - 1))]);
    }
  } while (c == paper_categories());
  return c;
}

void SimulatorOptions::validate() const {
  auto fail = [](const std::string& field, const std::string& what) {
    throw SimulatorOptionsError("simulator option '" + field + "': " + what);
  };
  auto probability = [&](double p, const char* field) {
    if (!(p >= 0.0 && p <= 1.0)) fail(field, "must be a probability in [0, 1]");
  };
  auto positive = [&](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v)) fail(field, "must be positive");
  };
  auto non_negative = [&](double v, const char* field) {
    if (!(v >= 0.0) || !std::isfinite(v)) fail(field, "must not be negative");
  };
  if (scenes < 1 || scenes > 999) fail("scenes", "must be in [1, 999]");
  if (min_place_settings < 0 || max_place_settings < min_place_settings || max_place_settings > 8) {
    fail("max_place_settings", "expected 0 <= min_place_settings <= max_place_settings <= 8");
  }
  for (auto [p, name] : {std::pair{p_dish, "p_dish"},
                         {p_fork, "p_fork"},
                         {p_knife, "p_knife"},
                         {p_spoon, "p_spoon"},
                         {p_mug, "p_mug"},
                         {p_sugar_pot, "p_sugar_pot"},
                         {p_milk_pot, "p_milk_pot"},
                         {p_coffee_jug, "p_coffee_jug"},
                         {p_table_sign, "p_table_sign"},
                         {dropout, "dropout"},
                         {miss_probability, "miss_probability"},
                         {small_accuracy, "small_accuracy"},
                         {other_accuracy, "other_accuracy"}}) {
    probability(p, name);
  }
  if (!(artifact_rate >= 0.0 && artifact_rate < 0.5)) fail("artifact_rate", "must be in [0, 0.5)");
  if (!(size_variation >= 0.0 && size_variation < 0.5)) fail("size_variation", "must be in [0, 0.5)");
  if (table_shape != TableShape::kMixed && table_shape != TableShape::kRectangular &&
      table_shape != TableShape::kRound) {
    fail("table_shape", "must be kMixed, kRectangular or kRound");
  }
  if (!(table_min_yaw >= -2.0 * M_PI && table_max_yaw <= 2.0 * M_PI && table_min_yaw <= table_max_yaw)) {
    fail("table_min_yaw", "expected -2 pi <= table_min_yaw <= table_max_yaw <= 2 pi (radians)");
  }
  if (table_placement == TablePlacement::kBox) {
    if (!(table_min_center.allFinite() && table_max_center.allFinite() &&
          (table_min_center.array() <= table_max_center.array()).all() &&
          table_min_center.cwiseAbs().maxCoeff() <= 1e4 && table_max_center.cwiseAbs().maxCoeff() <= 1e4)) {
      fail("table_min_center", "expected finite table_min_center <= table_max_center in each coordinate, within 10 km");
    }
  } else if (table_placement == TablePlacement::kDistance) {
    if (!(table_min_distance >= 0.0 && table_max_distance >= table_min_distance && table_max_distance <= 1e4)) {
      fail("table_min_distance", "expected 0 <= table_min_distance <= table_max_distance <= 10 km");
    }
  } else {
    fail("table_placement", "must be kBox or kDistance");
  }
  if (min_stops < 1 || max_stops < min_stops || max_stops > 20)
    fail("max_stops", "expected 1 <= min_stops <= max_stops <= 20");
  positive(dwell_time, "dwell_time");
  positive(drive_speed, "drive_speed");
  positive(frame_period, "frame_period");
  if (!(min_standoff > 0.2 && max_standoff >= min_standoff))
    fail("min_standoff", "expected 0.2 < min_standoff <= max_standoff");
  if (!(min_camera_height > 0.8 && max_camera_height >= min_camera_height)) {
    fail("min_camera_height", "expected 0.8 < min_camera_height <= max_camera_height (above the table)");
  }
  non_negative(pan_amplitude, "pan_amplitude");
  if (camera.width < 8 || camera.height < 8 || camera.width > 4096 || camera.height > 4096) {
    fail("camera", "width and height must be in [8, 4096]");
  }
  if (!(camera.fx > 0 && camera.fy > 0)) fail("camera", "fx and fy must be positive");
  if (!(camera.min_depth > 0 && camera.max_depth > camera.min_depth))
    fail("camera", "expected 0 < min_depth < max_depth");
  if (cloud_every < 0) fail("cloud_every", "must not be negative");
  non_negative(depth_noise, "depth_noise");
  probability(min_visible_fraction, "min_visible_fraction");
  probability(keep_visible_fraction, "keep_visible_fraction");
  if (keep_visible_fraction > min_visible_fraction)
    fail("keep_visible_fraction", "must not exceed min_visible_fraction");
  if (min_visible_pixels < 1) fail("min_visible_pixels", "must be at least 1");
  non_negative(localization_error, "localization_error");
  non_negative(localization_yaw_error, "localization_yaw_error");
  if (!(localization_yaw_error < 0.5)) fail("localization_yaw_error", "must be below 0.5 rad");
  non_negative(position_noise, "position_noise");
  if (!(size_noise >= 0.0 && size_noise < 0.3)) fail("size_noise", "must be in [0, 0.3)");
  probability(truth_rank_bias, "truth_rank_bias");
  if (category_order != CategoryOrder::kPaper && category_order != CategoryOrder::kPermuted) {
    fail("category_order", "must be kPaper or kPermuted");
  }
  if (objects_per_table < 0 || objects_per_table > kMaxObjectsPerTable) {
    fail("objects_per_table",
         "must be in [0, " + std::to_string(kMaxObjectsPerTable) + "] (0 = as the table setting gives)");
  }
  if (removals < 0) fail("removals", "must not be negative");
  if (fluents < 0) fail("fluents", "must not be negative");
}

namespace {

using detail::Random;
using Eigen::Vector2d;

enum Category { kSugarPot, kMilkPot, kCoffeeJug, kMug, kDish, kFork, kKnife, kSpoon, kTableSign };

// Typical size [dx, dy, dz] in metres of each category (dx along the object's
// long axis for cutlery).
Eigen::Vector3d typical_size(int category) {
  switch (category) {
    case kSugarPot: return {0.08, 0.08, 0.09};
    case kMilkPot: return {0.09, 0.07, 0.10};
    case kCoffeeJug: return {0.17, 0.13, 0.24};
    case kMug: return {0.094, 0.07, 0.084};
    case kDish: return {0.26, 0.26, 0.025};
    case kFork: return {0.19, 0.025, 0.015};
    case kKnife: return {0.215, 0.02, 0.012};
    case kSpoon: return {0.17, 0.035, 0.015};
    default: return {0.10, 0.06, 0.12};  // table sign (tent card)
  }
}

// The polygon of a table, counter-clockwise in the map. The number of draws
// before the shape's own ones does not depend on the options, so the default
// dataset is the one of the mixed shapes.
std::vector<Vector2d> make_table_polygon(const SimulatorOptions& options, Random& rng) {
  double kind = rng.uniform();
  if (options.table_shape == TableShape::kRectangular) kind = 0.25;
  if (options.table_shape == TableShape::kRound) kind = 0.7;
  std::vector<Vector2d> p;
  if (kind < 0.5) {  // rectangle
    const double l = rng.uniform(1.2, 2.2), w = rng.uniform(0.7, 1.0);
    p = {{0, 0}, {l, 0}, {l, w}, {0, w}};
  } else if (kind < 0.65) {  // square
    const double s = rng.uniform(0.8, 1.1);
    p = {{0, 0}, {s, 0}, {s, s}, {0, s}};
  } else if (kind < 0.8) {  // round (24-gon)
    const double r = rng.uniform(0.5, 0.65);
    for (int i = 0; i < 24; ++i) {
      const double a = 2.0 * M_PI * i / 24.0;
      p.emplace_back(r * std::cos(a), r * std::sin(a));
    }
  } else {  // L-shaped: two tables pushed together (not convex)
    const double l1 = rng.uniform(1.4, 2.0), w1 = rng.uniform(0.75, 0.9);
    const double w2 = rng.uniform(0.75, 0.9), l2 = rng.uniform(0.7, 1.0);
    p = {{0, 0}, {l1, 0}, {l1, w1 + l2}, {l1 - w2, w1 + l2}, {l1 - w2, w1}, {0, w1}};
  }
  // Centre, rotate and place it somewhere in the room.
  const Vector2d c = features::polygon_centroid(p);
  const double yaw = rng.uniform(options.table_min_yaw, options.table_max_yaw);
  // Two draws, the first for y and the second for x (the order in which the
  // datasets made before these options drew them).
  const double w = rng.uniform(), u = rng.uniform();
  Vector2d offset;
  if (options.table_placement == TablePlacement::kDistance) {
    const double d = options.table_min_distance + (options.table_max_distance - options.table_min_distance) * u;
    const double a = -M_PI + 2.0 * M_PI * w;
    offset = Vector2d(d * std::cos(a), d * std::sin(a));
  } else {
    const Vector2d lo = options.table_min_center, hi = options.table_max_center;
    offset = Vector2d(lo.x() + (hi.x() - lo.x()) * u, lo.y() + (hi.y() - lo.y()) * w);
  }
  const Eigen::Rotation2Dd rot(yaw);
  for (auto& v : p) v = rot * (v - c) + offset;
  return p;  // counter-clockwise
}

struct Placer {
  const std::vector<Vector2d>& polygon;
  std::vector<SimulatedObject>& objects;

  // Footprint corners of a box in the x-y plane.
  static std::array<Vector2d, 4> footprint(const features::OrientedBox& b) {
    const Eigen::Rotation2Dd r(b.yaw);
    const Vector2d c = b.center.head<2>();
    const double hx = b.size.x() / 2, hy = b.size.y() / 2;
    return {c + r * Vector2d(-hx, -hy), c + r * Vector2d(hx, -hy), c + r * Vector2d(hx, hy), c + r * Vector2d(-hx, hy)};
  }
  // Separating-axis test of two footprints grown by `clearance`.
  static bool overlap(const features::OrientedBox& a, const features::OrientedBox& b, double clearance) {
    const auto fa = footprint(a), fb = footprint(b);
    for (const double yaw : {a.yaw, a.yaw + M_PI / 2, b.yaw, b.yaw + M_PI / 2}) {
      const Vector2d axis(std::cos(yaw), std::sin(yaw));
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (const auto& q : fa) {
        amin = std::min(amin, q.dot(axis));
        amax = std::max(amax, q.dot(axis));
      }
      for (const auto& q : fb) {
        bmin = std::min(bmin, q.dot(axis));
        bmax = std::max(bmax, q.dot(axis));
      }
      if (amax + clearance < bmin || bmax + clearance < amin) return false;
    }
    return true;
  }
  bool fits(const features::OrientedBox& b, double clearance) const {
    for (const auto& q : footprint(b)) {
      if (!detail::point_in_polygon(polygon, q) || detail::distance_to_boundary(polygon, q) < 0.02) return false;
    }
    for (const auto& o : objects) {
      if (overlap(b, o.box, clearance)) return false;
    }
    return true;
  }
};

}  // namespace

SimulatedScene generate_scene(const SimulatorOptions& options, int index) {
  Random rng(options.seed, static_cast<std::uint64_t>(index), detail::kStreamScene);
  SimulatedScene scene;
  char name[32];
  std::snprintf(name, sizeof name, "scene_%02d", index + 1);
  scene.name = name;
  const double height = rng.uniform(0.72, 0.78);
  scene.table = features::Table::from_polygon(make_table_polygon(options, rng), height);
  const auto& poly = scene.table.polygon;

  std::vector<int> per_category(9, 0);
  auto make_box_from = [&](Random& draw, int category, Vector2d xy, double yaw) {
    features::OrientedBox b;
    Eigen::Vector3d s = typical_size(category);
    const double v = options.size_variation;
    const double scale = draw.uniform(1.0 - v, 1.0 + v);
    s.x() *= scale;
    s.y() *= (category == kDish || category == kSugarPot) ? scale : draw.uniform(1.0 - v, 1.0 + v);
    s.z() *= draw.uniform(1.0 - v, 1.0 + v);
    b.size = s;
    b.center = Eigen::Vector3d(xy.x(), xy.y(), height + s.z() / 2.0);
    b.yaw = detail::wrap_angle(yaw);
    return b;
  };
  auto make_box = [&](int category, Vector2d xy, double yaw) { return make_box_from(rng, category, xy, yaw); };
  auto add = [&](int category, const features::OrientedBox& b) {
    SimulatedObject o;
    o.category = category;
    o.id = paper_categories()[static_cast<std::size_t>(category)] + "_" +
           std::to_string(++per_category[static_cast<std::size_t>(category)]);
    o.box = b;
    scene.objects.push_back(std::move(o));
  };
  Placer placer{poly, scene.objects};

  // Candidate place settings: points along the boundary every 0.15 m, with the
  // inward normal of their edge.
  struct Slot {
    Vector2d point, tangent, normal;
  };
  std::vector<Slot> slots;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const double len = (b - a).norm();
    const Vector2d t = (b - a) / len;
    const Vector2d n(-t.y(), t.x());  // inward for a counter-clockwise polygon
    for (double s = 0.2; s <= len - 0.2; s += 0.15) slots.push_back({a + t * s, t, n});
  }
  // Round tables have short edges: use one slot per edge midpoint instead.
  if (slots.empty()) {
    const Vector2d c = scene.table.center;
    for (std::size_t i = 0; i < poly.size(); i += 2) {
      const Vector2d m = 0.5 * (poly[i] + poly[(i + 1) % poly.size()]);
      const Vector2d n = (c - m).normalized();
      slots.push_back({m, Vector2d(n.y(), -n.x()), n});
    }
  }
  const int settings = rng.integer(options.min_place_settings, options.max_place_settings);
  int placed = 0;
  for (int attempt = 0; attempt < 60 && placed < settings && !slots.empty(); ++attempt) {
    const Slot& s = slots[static_cast<std::size_t>(rng.integer(0, static_cast<int>(slots.size()) - 1))];
    const double r = 0.5 * typical_size(kDish).x();
    const double along_n = std::atan2(s.normal.y(), s.normal.x());
    auto at = [&](double u, double w) {  // place-setting coordinates: u along the edge, w inwards
      return Vector2d(s.point + s.tangent * (u + rng.normal(0.0, 0.008)) +
                      s.normal * (0.03 + r + w + rng.normal(0.0, 0.008)));
    };
    std::vector<std::pair<int, features::OrientedBox>> items;
    if (rng.bernoulli(options.p_dish)) items.emplace_back(kDish, make_box(kDish, at(0.0, 0.0), along_n));
    const double jitter = 0.12;
    if (rng.bernoulli(options.p_fork))
      items.emplace_back(kFork, make_box(kFork, at(-(r + 0.045), 0.0), along_n + rng.uniform(-jitter, jitter)));
    const bool knife = rng.bernoulli(options.p_knife);
    if (knife) items.emplace_back(kKnife, make_box(kKnife, at(r + 0.04, 0.0), along_n + rng.uniform(-jitter, jitter)));
    if (rng.bernoulli(options.p_spoon)) {
      items.emplace_back(
          kSpoon, make_box(kSpoon, at(knife ? r + 0.085 : r + 0.045, 0.0), along_n + rng.uniform(-jitter, jitter)));
    }
    if (rng.bernoulli(options.p_mug)) {
      items.emplace_back(kMug, make_box(kMug, at(r + 0.1, r + 0.06), rng.uniform(-M_PI, M_PI)));
    }
    if (items.empty()) {
      ++placed;
      continue;
    }
    // The whole setting must fit on the table, clear of what is already there.
    std::vector<SimulatedObject> probe = scene.objects;
    Placer check{poly, probe};
    bool ok = true;
    for (const auto& [c, b] : items) {
      if (!check.fits(b, 0.005)) {
        ok = false;
        break;
      }
      probe.push_back({"", c, b});
    }
    if (!ok) continue;
    for (const auto& [c, b] : items) add(c, b);
    ++placed;
  }

  // Shared items in the middle of the table.
  const std::pair<int, double> shared[] = {{kSugarPot, options.p_sugar_pot},
                                           {kMilkPot, options.p_milk_pot},
                                           {kCoffeeJug, options.p_coffee_jug},
                                           {kTableSign, options.p_table_sign}};
  Eigen::AlignedBox2d bounds;
  for (const auto& v : poly) bounds.extend(v);
  for (const auto& [category, p] : shared) {
    if (!rng.bernoulli(p)) continue;
    for (int attempt = 0; attempt < 200; ++attempt) {
      const Vector2d xy(rng.uniform(bounds.min().x(), bounds.max().x()),
                        rng.uniform(bounds.min().y(), bounds.max().y()));
      const auto b = make_box(category, xy, rng.uniform(-M_PI, M_PI));
      if (detail::point_in_polygon(poly, xy) && detail::distance_to_boundary(poly, xy) > 0.2 && placer.fits(b, 0.03)) {
        add(category, b);
        break;
      }
    }
  }

  // objects_per_table: the setting cut after its first N objects, or extra
  // objects scattered on the free table top, from a stream of their own (the
  // setting above is the default's).
  const auto wanted = static_cast<std::size_t>(options.objects_per_table);
  if (wanted > 0 && scene.objects.size() > wanted) scene.objects.resize(wanted);
  if (wanted > scene.objects.size()) {
    Random extra(options.seed, static_cast<std::uint64_t>(index), detail::kStreamExtraObjects);
    // Each category drawn in proportion to its share among the default
    // dataset's objects over its typical footprint, so that every category
    // covers about as much of the table as it does there (cutlery, mugs and
    // pots are many, dishes few); a category that found no room is drawn no
    // more, so smaller ones fill the gaps.
    const double shares[] = {9, 11, 9, 22, 30, 23, 16, 16, 8};
    std::vector<double> weights;
    for (int c = 0; c < 9; ++c) weights.push_back(shares[c] / (typical_size(c).x() * typical_size(c).y()));
    while (scene.objects.size() < wanted) {
      if (std::all_of(weights.begin(), weights.end(), [](double w) { return w == 0.0; })) {
        char area[32];
        std::snprintf(area, sizeof area, "%.2f", std::abs(features::polygon_signed_area2(poly)) / 2.0);
        throw SimulatorOptionsError("simulator option 'objects_per_table': the table of " + scene.name + " (" + area +
                                    " m^2) has room for " + std::to_string(scene.objects.size()) + " of the " +
                                    std::to_string(wanted) + " objects; ask for fewer");
      }
      const int category = extra.choose(weights);
      bool placed_one = false;
      for (int attempt = 0; attempt < 400 && !placed_one; ++attempt) {
        const Vector2d xy(extra.uniform(bounds.min().x(), bounds.max().x()),
                          extra.uniform(bounds.min().y(), bounds.max().y()));
        const auto b = make_box_from(extra, category, xy, extra.uniform(-M_PI, M_PI));
        if (placer.fits(b, 0.005)) {
          add(category, b);
          placed_one = true;
        }
      }
      if (!placed_one) weights[static_cast<std::size_t>(category)] = 0.0;
    }
  }
  return scene;
}

}  // namespace anchoring
