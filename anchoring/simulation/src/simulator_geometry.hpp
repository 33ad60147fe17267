#pragma once
// Small geometric helpers of the simulator.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "features/oriented_box.hpp"

namespace anchoring::detail {

inline double wrap_angle(double a) {
  while (a > M_PI) a -= 2.0 * M_PI;
  while (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

/// Even-odd rule; works for either winding and non-convex polygons.
inline bool point_in_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

inline double distance_to_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

inline double distance_to_boundary(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i)
    d = std::min(d, distance_to_segment(poly[i], poly[(i + 1) % poly.size()], p));
  return d;
}

/// Largest t >= 0 with c + t * dir on the polygon boundary (the far exit of a
/// ray from an inside point).
inline double ray_exit(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& c, const Eigen::Vector2d& dir) {
  double best = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], e = poly[(i + 1) % poly.size()] - poly[i];
    const double den = dir.x() * e.y() - dir.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d ac = a - c;
    const double t = (ac.x() * e.y() - ac.y() * e.x()) / den;
    const double s = (ac.x() * dir.y() - ac.y() * dir.x()) / den;
    if (t >= 0 && s >= 0 && s <= 1) best = std::max(best, t);
  }
  return best;
}

/// Entry distance along the ray o + t d (t > 0) into an oriented box, or
/// infinity when the ray misses it.
inline double ray_box(const features::OrientedBox& box, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const Eigen::Vector3d rel = o - box.center;
  // Into box coordinates (rotate by -yaw about z).
  const Eigen::Vector3d lo(c * rel.x() + s * rel.y(), -s * rel.x() + c * rel.y(), rel.z());
  const Eigen::Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double h = 0.5 * box.size[i];
    if (std::abs(ld[i]) < 1e-15) {
      if (std::abs(lo[i]) > h) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (-h - lo[i]) / ld[i], tb = (h - lo[i]) / ld[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0 > 0.0 ? t0 : std::numeric_limits<double>::infinity();
}

/// Orientation of a camera optical frame (z forward, x right, y down) looking
/// along `forward` with the map's z axis up.
inline Eigen::Quaterniond look_along(const Eigen::Vector3d& forward) {
  const Eigen::Vector3d z = forward.normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return Eigen::Quaterniond(r).normalized();
}

}  // namespace anchoring::detail
