#include "anchoring/removed_object_detector.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pgm/enum_names.hpp"
#include "pgm/errors.hpp"

namespace anchoring {

namespace {

constexpr pgm::EnumName<RemovalCheck> kRemovalCheckNames[] = {{RemovalCheck::kNotFullyInView, "not-fully-in-view"},
                                                              {RemovalCheck::kPresentOrOccluded, "present-or-occluded"},
                                                              {RemovalCheck::kRemoved, "removed"}};

}  // namespace

std::string to_string(RemovalCheck c) { return std::string(pgm::name_of(kRemovalCheckNames, c)); }

void RemovedObjectOptions::validate() const {
  if (min_points < 1) throw pgm::OptionsError("RemovedObjectOptions.min_points must be >= 1");
  if (!(min_fraction > 0.0) || !std::isfinite(min_fraction)) {
    throw pgm::OptionsError("RemovedObjectOptions.min_fraction must be finite and > 0");
  }
  if (!(inside_margin >= 0.0) || !std::isfinite(inside_margin)) {
    throw pgm::OptionsError("RemovedObjectOptions.inside_margin must be finite and >= 0");
  }
}

bool ConvexHull::contains(const Eigen::Vector3d& p, double margin) const {
  for (std::size_t k = 0; k < normals.size(); ++k) {
    if (normals[k].dot(p) > offsets[k] - margin) return false;
  }
  return true;
}

ConvexHull convex_hull_planes(const std::vector<Eigen::Vector3d>& points) {
  // Brute force over triples: a plane through three points is a face when no
  // point lies on its outer side. With 9 points that is 84 triples, cheaper
  // than a general hull algorithm and exact for the coplanar box faces, which
  // come out once each after the duplicate check below.
  double scale = 0.0;
  for (const auto& p : points) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  const double eps = 1e-9 * std::max(scale, 1.0);
  ConvexHull hull;
  const std::size_t n = points.size();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      for (std::size_t c = b + 1; c < n; ++c) {
        Eigen::Vector3d normal = (points[b] - points[a]).cross(points[c] - points[a]);
        const double len = normal.norm();
        if (len <= eps * std::max(scale, 1.0)) continue;  // collinear
        normal /= len;
        double offset = normal.dot(points[a]);
        bool above = false, below = false;
        for (std::size_t k = 0; k < n; ++k) {
          const double d = normal.dot(points[k]) - offset;
          if (d > eps) above = true;
          if (d < -eps) below = true;
        }
        if (above && below) continue;
        if (!above && !below) continue;  // all points coplanar: no volume
        if (above) {
          normal = -normal;
          offset = -offset;
        }
        bool duplicate = false;
        for (std::size_t k = 0; k < hull.normals.size() && !duplicate; ++k) {
          duplicate = hull.normals[k].dot(normal) > 1.0 - 1e-9 && std::abs(hull.offsets[k] - offset) <= eps;
        }
        if (!duplicate) {
          hull.normals.push_back(normal);
          hull.offsets.push_back(offset);
        }
      }
    }
  }
  return hull;
}

namespace {

// Area of the convex hull of a few image points (Andrew's monotone chain and
// the shoelace formula).
double convex_area(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0.0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(h[k - 2], h[k - 1], p[i]) <= 0.0) --k;
    h[k++] = p[i];
  }
  double area = 0.0;
  for (std::size_t i = 0; i + 1 < k; ++i) area += h[i].x() * h[i + 1].y() - h[i + 1].x() * h[i].y();
  return 0.5 * std::abs(area);
}

}  // namespace

RemovedObjectDetector::RemovedObjectDetector(RemovedObjectOptions options) : options_(options) { options_.validate(); }

RemovalResult RemovedObjectDetector::check(const features::OrientedBox& last_box, const CameraPose& pose,
                                           const CameraIntrinsics& camera, const features::OrganizedCloud& cloud,
                                           std::optional<double> support_height) const {
  if (cloud.width != camera.width || cloud.height != camera.height) {
    throw std::invalid_argument("removed-object detection: cloud is " + std::to_string(cloud.width) + " x " +
                                std::to_string(cloud.height) + ", camera image is " + std::to_string(camera.width) +
                                " x " + std::to_string(camera.height));
  }
  RemovalResult result;
  features::OrientedBox box = last_box;
  if (support_height) {
    const double bottom = box.center.z() - 0.5 * box.size.z();
    const double top = box.center.z() + 0.5 * box.size.z();
    if (bottom < *support_height && top > *support_height) {
      box.center.z() = 0.5 * (*support_height + top);
      box.size.z() = top - *support_height;
    }
  }
  // Lines 2-8: corners in the camera frame (B'), projected (B''), frustum test.
  std::vector<Eigen::Vector3d> hull_points;
  hull_points.reserve(9);
  std::vector<Eigen::Vector2d> pixels;
  pixels.reserve(8);
  double u_lo = camera.width, u_hi = 0.0, v_lo = camera.height, v_hi = 0.0;
  for (const Eigen::Vector3d& corner_map : box.corners()) {
    const Eigen::Vector3d b = pose.to_camera(corner_map);
    if (b.z() < camera.min_depth || b.z() > camera.max_depth) return result;
    const double u = camera.fx * b.x() / b.z() + camera.cx;
    const double v = camera.fy * b.y() / b.z() + camera.cy;
    if (u < 0.0 || u > camera.width || v < 0.0 || v > camera.height) return result;
    u_lo = std::min(u_lo, u);
    u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v);
    v_hi = std::max(v_hi, v);
    hull_points.push_back(b);
    pixels.emplace_back(u, v);
  }
  // Line 10: the hull of the corners and the camera origin.
  hull_points.emplace_back(Eigen::Vector3d::Zero());
  const ConvexHull hull = convex_hull_planes(hull_points);
  // Lines 11-13: only pixels in the window of the projected corners can hold
  // points inside the hull. Pixel (u, v) covers [u - 0.5, u + 0.5).
  result.u_min = std::max(0, static_cast<int>(std::floor(u_lo + 0.5)));
  result.u_max = std::min(camera.width - 1, static_cast<int>(std::floor(u_hi + 0.5)));
  result.v_min = std::max(0, static_cast<int>(std::floor(v_lo + 0.5)));
  result.v_max = std::min(camera.height - 1, static_cast<int>(std::floor(v_hi + 0.5)));
  const std::size_t planes = hull.normals.size();
  // Flattened float planes for the inner loop. The margin applies to the
  // faces of the box only: a face through the camera origin has offset 0.
  double scale = 0.0;
  for (const auto& p : hull_points) scale = std::max(scale, p.norm());
  std::array<Eigen::Vector4f, 16> plane{};
  const std::size_t used = std::min<std::size_t>(planes, plane.size());
  for (std::size_t k = 0; k < used; ++k) {
    const bool box_face = std::abs(hull.offsets[k]) > 1e-7 * std::max(scale, 1.0);
    plane[k] << hull.normals[k].cast<float>(),
        static_cast<float>(hull.offsets[k] - (box_face ? options_.inside_margin : 0.0));
  }
  int inside = 0;
  for (int v = result.v_min; v <= result.v_max; ++v) {
    const Eigen::Vector3f* row = cloud.points.data() + static_cast<std::size_t>(v) * cloud.width;
    for (int u = result.u_min; u <= result.u_max; ++u) {
      const Eigen::Vector3f& p = row[u];
      if (!features::OrganizedCloud::is_valid(p)) continue;
      bool in = true;
      for (std::size_t k = 0; k < used && in; ++k) {
        in = plane[k].head<3>().dot(p) <= plane[k].w();
      }
      if (in) ++inside;
    }
  }
  result.points_inside = inside;
  result.projected_area = convex_area(std::move(pixels));
  const double capped = std::ceil(options_.min_fraction * result.projected_area);
  result.threshold = std::max(1, capped < options_.min_points ? static_cast<int>(capped) : options_.min_points);
  result.outcome = inside >= result.threshold ? RemovalCheck::kPresentOrOccluded : RemovalCheck::kRemoved;
  return result;
}

}  // namespace anchoring
