#include "features/oriented_box.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace features {

std::array<Eigen::Vector3d, 8> OrientedBox::corners() const {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  const double hx = 0.5 * size.x();
  const double hy = 0.5 * size.y();
  const double hz = 0.5 * size.z();
  constexpr double kSx[4] = {-1.0, 1.0, 1.0, -1.0};
  constexpr double kSy[4] = {-1.0, -1.0, 1.0, 1.0};
  std::array<Eigen::Vector3d, 8> out;
  for (int level = 0; level < 2; ++level) {
    const double z = center.z() + (level == 0 ? -hz : hz);
    for (int k = 0; k < 4; ++k) {
      const double lx = kSx[k] * hx;
      const double ly = kSy[k] * hy;
      out[static_cast<std::size_t>(4 * level + k)] =
          Eigen::Vector3d(center.x() + c * lx - s * ly, center.y() + s * lx + c * ly, z);
    }
  }
  return out;
}

bool OrientedBox::contains(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - center;
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  const double lx = c * d.x() + s * d.y();
  const double ly = -s * d.x() + c * d.y();
  return std::abs(lx) <= 0.5 * size.x() && std::abs(ly) <= 0.5 * size.y() && std::abs(d.z()) <= 0.5 * size.z();
}

namespace {

// A convex polygon of at most 8 vertices (a rectangle clipped by the four
// half-planes of another rectangle has at most 8).
struct Polygon8 {
  std::array<Eigen::Vector2d, 12> v;
  int n = 0;
};

// Footprint corners, counter-clockwise seen from above.
Polygon8 footprint(const OrientedBox& b) {
  const double c = std::cos(b.yaw);
  const double s = std::sin(b.yaw);
  const double hx = 0.5 * b.size.x();
  const double hy = 0.5 * b.size.y();
  constexpr double kSx[4] = {-1.0, 1.0, 1.0, -1.0};
  constexpr double kSy[4] = {-1.0, -1.0, 1.0, 1.0};
  Polygon8 p;
  for (int k = 0; k < 4; ++k) {
    const double lx = kSx[k] * hx;
    const double ly = kSy[k] * hy;
    p.v[static_cast<std::size_t>(p.n++)] =
        Eigen::Vector2d(b.center.x() + c * lx - s * ly, b.center.y() + s * lx + c * ly);
  }
  return p;
}

// Keeps the part of `in` on the left of the directed line from a to b
// (Sutherland-Hodgman, one edge).
Polygon8 clip(const Polygon8& in, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  auto side = [&](const Eigen::Vector2d& p) { return d.x() * (p.y() - a.y()) - d.y() * (p.x() - a.x()); };
  Polygon8 out;
  for (int i = 0; i < in.n; ++i) {
    const Eigen::Vector2d& p = in.v[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& q = in.v[static_cast<std::size_t>((i + 1) % in.n)];
    const double sp = side(p);
    const double sq = side(q);
    if (sp >= 0.0) out.v[static_cast<std::size_t>(out.n++)] = p;
    if ((sp > 0.0 && sq < 0.0) || (sp < 0.0 && sq > 0.0)) {
      const double t = sp / (sp - sq);
      out.v[static_cast<std::size_t>(out.n++)] = p + t * (q - p);
    }
    if (out.n >= static_cast<int>(out.v.size()) - 1) break;  // cannot happen for convex input
  }
  return out;
}

double area(const Polygon8& p) {
  double twice = 0.0;
  for (int i = 0; i < p.n; ++i) {
    const Eigen::Vector2d& a = p.v[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& b = p.v[static_cast<std::size_t>((i + 1) % p.n)];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return std::max(0.0, 0.5 * twice);
}

double volume(const OrientedBox& b) {
  return std::max(0.0, b.size.x()) * std::max(0.0, b.size.y()) * std::max(0.0, b.size.z());
}

}  // namespace

double intersection_volume(const OrientedBox& a, const OrientedBox& b) {
  const double z0 = std::max(a.center.z() - 0.5 * a.size.z(), b.center.z() - 0.5 * b.size.z());
  const double z1 = std::min(a.center.z() + 0.5 * a.size.z(), b.center.z() + 0.5 * b.size.z());
  if (!(z1 > z0) || !(volume(a) > 0.0) || !(volume(b) > 0.0)) return 0.0;
  // Quick reject: footprints farther apart than their half-diagonals.
  const double ra = 0.5 * std::hypot(a.size.x(), a.size.y());
  const double rb = 0.5 * std::hypot(b.size.x(), b.size.y());
  if ((a.center - b.center).head<2>().norm() >= ra + rb) return 0.0;
  Polygon8 p = footprint(a);
  const Polygon8 q = footprint(b);
  for (int k = 0; k < q.n && p.n > 0; ++k) {
    p = clip(p, q.v[static_cast<std::size_t>(k)], q.v[static_cast<std::size_t>((k + 1) % q.n)]);
  }
  return p.n >= 3 ? area(p) * (z1 - z0) : 0.0;
}

double intersection_over_union(const OrientedBox& a, const OrientedBox& b) {
  const double inter = intersection_volume(a, b);
  const double uni = volume(a) + volume(b) - inter;
  if (!(uni > 0.0)) return 0.0;
  return std::clamp(inter / uni, 0.0, 1.0);
}

}  // namespace features
