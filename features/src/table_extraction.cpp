#include "features/table_extraction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/Vertices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/concave_hull.h>
#include <pcl/surface/convex_hull.h>

#include "features/polygon.hpp"

namespace features {

void TableExtractionOptions::validate() const {
  auto fail = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("TableExtractionOptions." + field + ": " + what);
  };
  if (!(distance_threshold > 0.0) || !std::isfinite(distance_threshold))
    fail("distance_threshold", "must be a positive number of metres");
  if (!(max_normal_angle >= 0.0) || !(max_normal_angle < 1.5707963267948966))
    fail("max_normal_angle", "must be in [0, pi/2) radians");
  if (max_iterations < 1) fail("max_iterations", "must be at least 1");
  if (min_inliers < 3) fail("min_inliers", "must be at least 3");
  if (stride < 1) fail("stride", "must be at least 1");
  if (std::isnan(min_height) || std::isnan(max_height) || !(min_height <= max_height))
    fail("min_height", "must not exceed max_height");
  if (!(concave_alpha > 0.0) || !std::isfinite(concave_alpha))
    fail("concave_alpha", "must be a positive number of metres");
  if (!(simplify_tolerance >= 0.0) || !std::isfinite(simplify_tolerance))
    fail("simplify_tolerance", "must be a non-negative number of metres");
}

void simplify_polygon(std::vector<Eigen::Vector2d>& polygon, double tolerance) {
  if (!(tolerance > 0.0)) return;
  auto deviation = [&](std::size_t k) {
    const std::size_t n = polygon.size();
    const Eigen::Vector2d& a = polygon[(k + n - 1) % n];
    const Eigen::Vector2d& p = polygon[k];
    const Eigen::Vector2d& b = polygon[(k + 1) % n];
    const Eigen::Vector2d ab = b - a;
    const double len = ab.norm();
    if (len == 0.0) return (p - a).norm();
    return std::abs(ab.x() * (p.y() - a.y()) - ab.y() * (p.x() - a.x())) / len;
  };
  while (polygon.size() > 3) {
    std::size_t best = 0;
    double best_dev = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < polygon.size(); ++k) {
      const double d = deviation(k);
      if (d < best_dev) {
        best_dev = d;
        best = k;
      }
    }
    if (!(best_dev < tolerance)) break;
    polygon.erase(polygon.begin() + static_cast<std::ptrdiff_t>(best));
  }
}

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// The polygon with the largest area among the hull's polygons; empty if none.
std::vector<Eigen::Vector2d> largest_polygon(const Cloud& hull_points, const std::vector<pcl::Vertices>& polygons) {
  std::vector<Eigen::Vector2d> best;
  double best_area = 0.0;
  std::vector<Eigen::Vector2d> poly;
  for (const auto& v : polygons) {
    poly.clear();
    for (auto idx : v.vertices) {
      if (idx < 0 || static_cast<std::size_t>(idx) >= hull_points.size()) continue;
      const auto& q = hull_points[idx];
      poly.emplace_back(q.x, q.y);
    }
    // PCL may repeat the first vertex at the end.
    if (poly.size() > 1 && poly.front() == poly.back()) poly.pop_back();
    const double area = std::abs(polygon_signed_area2(poly));
    if (is_proper_polygon(poly) && area > best_area) {
      best_area = area;
      best = poly;
    }
  }
  return best;
}

std::vector<Eigen::Vector2d> hull_polygon(const Cloud::Ptr& flat, TableHull kind, double alpha) {
  Cloud hull_points;
  std::vector<pcl::Vertices> polygons;
  if (kind == TableHull::kConcave) {
    pcl::ConcaveHull<pcl::PointXYZ> hull;
    hull.setInputCloud(flat);
    hull.setAlpha(alpha);
    hull.setDimension(2);
    hull.reconstruct(hull_points, polygons);
  } else {
    pcl::ConvexHull<pcl::PointXYZ> hull;
    hull.setInputCloud(flat);
    hull.setDimension(2);
    hull.reconstruct(hull_points, polygons);
  }
  return largest_polygon(hull_points, polygons);
}

}  // namespace

TableExtractionResult extract_table(const OrganizedCloud& cloud, const Eigen::Isometry3d& camera_to_map,
                                    const TableExtractionOptions& options) {
  options.validate();
  if (cloud.width < 0 || cloud.height < 0 ||
      cloud.points.size() != static_cast<std::size_t>(cloud.width) * static_cast<std::size_t>(cloud.height)) {
    throw std::invalid_argument("extract_table: cloud has " + std::to_string(cloud.points.size()) +
                                " points, expected width * height = " + std::to_string(cloud.width) + " * " +
                                std::to_string(cloud.height));
  }
  TableExtractionResult result;
  Cloud::Ptr map_points(new Cloud);
  map_points->reserve(cloud.points.size() / static_cast<std::size_t>(options.stride * options.stride) + 1);
  for (int v = 0; v < cloud.height; v += options.stride) {
    for (int u = 0; u < cloud.width; u += options.stride) {
      const Eigen::Vector3f& p = cloud.at(u, v);
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) continue;
      const Eigen::Vector3d m = camera_to_map * p.cast<double>();
      if (m.z() < options.min_height || m.z() > options.max_height) continue;
      map_points->push_back(
          pcl::PointXYZ(static_cast<float>(m.x()), static_cast<float>(m.y()), static_cast<float>(m.z())));
    }
  }
  result.valid_points = map_points->size();
  if (map_points->size() < options.min_inliers) return result;

  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setAxis(Eigen::Vector3f::UnitZ());
  seg.setEpsAngle(options.max_normal_angle);
  seg.setDistanceThreshold(options.distance_threshold);
  seg.setMaxIterations(options.max_iterations);
  seg.setInputCloud(map_points);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  seg.segment(inliers, coefficients);
  if (inliers.indices.size() < options.min_inliers || coefficients.values.size() != 4) return result;

  Eigen::Vector4d plane(coefficients.values[0], coefficients.values[1], coefficients.values[2], coefficients.values[3]);
  const double nn = plane.head<3>().norm();
  if (!(nn > 0.0) || !plane.allFinite()) return result;
  plane /= nn;
  if (plane.z() < 0.0) plane = -plane;

  Cloud::Ptr flat(new Cloud);
  flat->reserve(inliers.indices.size());
  double z_sum = 0.0;
  for (int idx : inliers.indices) {
    const auto& p = (*map_points)[static_cast<std::size_t>(idx)];
    z_sum += p.z;
    flat->push_back(pcl::PointXYZ(p.x, p.y, 0.0f));
  }
  const double height = z_sum / static_cast<double>(inliers.indices.size());

  std::vector<Eigen::Vector2d> polygon = hull_polygon(flat, options.hull, options.concave_alpha);
  if (polygon.empty() && options.hull == TableHull::kConcave) {
    polygon = hull_polygon(flat, TableHull::kConvex, options.concave_alpha);
    result.used_convex_fallback = true;
  }
  if (polygon.empty()) return result;
  if (polygon_signed_area2(polygon) < 0.0) std::reverse(polygon.begin(), polygon.end());
  simplify_polygon(polygon, options.simplify_tolerance);

  result.found = true;
  result.inlier_count = inliers.indices.size();
  result.plane = plane;
  result.table = Table::from_polygon(std::move(polygon), height);
  return result;
}

}  // namespace features
