#include "features/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace features {

double polygon_signed_area2(std::span<const Eigen::Vector2d> polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return 0.0;
  double a = 0.0;
  // Relative to the first vertex: keeps the sum accurate far from the origin.
  const Eigen::Vector2d o = polygon[0];
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const Eigen::Vector2d p = polygon[k] - o;
    const Eigen::Vector2d q = polygon[k + 1] - o;
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a;
}

bool is_proper_polygon(std::span<const Eigen::Vector2d> polygon) {
  if (polygon.size() < 3) return false;
  double extent2 = 0.0;
  for (const auto& p : polygon) extent2 = std::max(extent2, (p - polygon[0]).squaredNorm());
  const double a = std::abs(polygon_signed_area2(polygon));
  return std::isfinite(a) && extent2 > 0.0 && a > 1e-12 * extent2;
}

namespace {

// Even-odd crossing test for a proper polygon (border handling is done by the caller).
bool crossing_inside(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

}  // namespace

BorderProximity border_proximity(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p) {
  BorderProximity r;
  const std::size_t n = polygon.size();
  r.nearest_point = p;
  if (n == 0) return r;
  if (n == 1) {
    r.nearest_point = polygon[0];
    r.distance = (p - polygon[0]).norm();
    r.signed_distance = -r.distance;
    r.edge_index = 0;
    return r;
  }
  // Zero-length edges are skipped: their point is also an endpoint of a
  // neighbouring edge, and they have no direction.
  double best2 = std::numeric_limits<double>::infinity();
  int best_edge = -1;
  Eigen::Vector2d best_point = polygon[0];
  Eigen::Vector2d best_dir = Eigen::Vector2d::UnitX();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d ab = polygon[(i + 1) % n] - a;
    const double len2 = ab.squaredNorm();
    if (!(len2 > 0.0)) continue;
    const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
    const Eigen::Vector2d q = a + t * ab;
    const double d2 = (p - q).squaredNorm();
    if (d2 < best2) {
      best2 = d2;
      best_edge = static_cast<int>(i);
      best_point = q;
      best_dir = ab / std::sqrt(len2);
    }
  }
  if (best_edge < 0) {  // all vertices coincide
    best2 = (p - polygon[0]).squaredNorm();
    best_edge = 0;
  }
  r.distance = std::sqrt(best2);
  r.nearest_point = best_point;
  r.edge_index = best_edge;
  r.edge_direction = best_dir;
  if (r.distance <= kPolygonBorderTolerance) {
    r.signed_distance = 0.0;
  } else {
    const bool inside = is_proper_polygon(polygon) && crossing_inside(polygon, p);
    r.signed_distance = inside ? r.distance : -r.distance;
  }
  if (!std::isfinite(r.distance)) {
    r = BorderProximity{};
  }
  return r;
}

PolygonLocation point_location(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p) {
  const BorderProximity b = border_proximity(polygon, p);
  if (polygon.empty()) return PolygonLocation::kOutside;
  if (b.distance <= kPolygonBorderTolerance) return PolygonLocation::kOnBorder;
  return b.signed_distance > 0.0 ? PolygonLocation::kInside : PolygonLocation::kOutside;
}

bool point_in_polygon(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p) {
  return point_location(polygon, p) == PolygonLocation::kInside;
}

double signed_border_distance(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p) {
  return border_proximity(polygon, p).signed_distance;
}

}  // namespace features
