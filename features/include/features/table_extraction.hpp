#pragma once
// Table extraction from an organized point cloud (Section 4.3.2: "The table
// boundary is computed from the sensor data"): the dominant horizontal plane
// found by RANSAC, the hull of its inliers as the table polygon, the
// polygon's area centroid as the table centre and the inliers' mean height.
//
// Steps:
// 1. Every `stride`-th valid point in both image directions is moved into the
//    map frame with `camera_to_map`; points outside [min_height, max_height]
//    (map z) are dropped (use this to exclude the floor).
// 2. RANSAC (PCL SACSegmentation, model SACMODEL_PERPENDICULAR_PLANE about the
//    map z axis, fixed seed, so results are reproducible) finds the plane with
//    most inliers whose normal is within max_normal_angle of z.
// 3. The inliers' x-y positions give the polygon: by default their concave hull
//    (PCL ConcaveHull, alpha = concave_alpha), since the paper's tables need not
//    be convex; the largest polygon is kept. If the concave hull fails (no proper
//    polygon), the convex hull is used and `used_convex_fallback` is set. With
//    TableHull::kConvex the convex hull is used directly. The polygon is then
//    simplified: vertices closer than simplify_tolerance to the line through
//    their neighbours are removed (0 keeps every hull vertex). The polygon is
//    counter-clockwise.
// 4. Height: mean map z of the inliers; centre: polygon_centroid.
// PCL is an implementation detail; this header does not include it.

#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "features/organized_cloud.hpp"
#include "features/table.hpp"

namespace features {

enum class TableHull { kConcave, kConvex };

struct TableExtractionOptions {
  /// RANSAC inlier threshold: distance from the plane, metres.
  double distance_threshold = 0.015;
  /// Largest angle between the plane normal and map z, radians.
  double max_normal_angle = 10.0 * 3.14159265358979323846 / 180.0;
  /// RANSAC iterations.
  int max_iterations = 1000;
  /// Fewest inliers for a plane to count as a table.
  std::size_t min_inliers = 200;
  /// Use every stride-th pixel in u and v (1 = all).
  int stride = 2;
  /// Only points with map z in [min_height, max_height] (metres) take part.
  double min_height = -std::numeric_limits<double>::infinity();
  double max_height = std::numeric_limits<double>::infinity();
  /// Hull of the inliers.
  TableHull hull = TableHull::kConcave;
  /// ConcaveHull alpha (metres): smaller follows the points more closely; it
  /// must exceed the sample spacing (stride x pixel footprint). Reflex
  /// (inward) corners are cut by up to about 0.6 alpha.
  double concave_alpha = 0.05;
  /// Polygon simplification tolerance, metres (0 = none).
  double simplify_tolerance = 0.005;

  /// Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

struct TableExtractionResult {
  bool found = false;                               // false: no horizontal plane with min_inliers inliers
  Table table;                                      // valid when found
  std::size_t valid_points = 0;                     // points that took part (after stride and height range)
  std::size_t inlier_count = 0;                     // RANSAC inliers of the plane
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();  // map frame: n . x + d = 0, n up, |n| = 1
  bool used_convex_fallback = false;
};

/// Extracts the table from `cloud` (camera frame) seen from `camera_to_map`.
/// Throws std::invalid_argument for invalid options or a cloud whose point
/// count is not width * height. Finding no table is not an error (found = false).
TableExtractionResult extract_table(const OrganizedCloud& cloud, const Eigen::Isometry3d& camera_to_map,
                                    const TableExtractionOptions& options = {});

/// Removes, repeatedly, the vertex closest to the line through its neighbours
/// while that distance is below `tolerance` (metres); never below 3 vertices.
void simplify_polygon(std::vector<Eigen::Vector2d>& polygon, double tolerance);

}  // namespace features
