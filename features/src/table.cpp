#include "features/table.hpp"

#include <cmath>

namespace features {

Eigen::Vector2d polygon_centroid(const std::vector<Eigen::Vector2d>& polygon) {
  if (polygon.empty()) return Eigen::Vector2d::Zero();
  double twice_area = 0.0;
  Eigen::Vector2d acc = Eigen::Vector2d::Zero();
  const std::size_t n = polygon.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d& p = polygon[k];
    const Eigen::Vector2d& q = polygon[(k + 1) % n];
    const double cross = p.x() * q.y() - q.x() * p.y();
    twice_area += cross;
    acc += (p + q) * cross;
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : polygon) mean += p;
  mean /= static_cast<double>(n);
  // Relative threshold: a polygon whose area is negligible against its extent
  // is degenerate (collinear points), and its vertex mean is the only stable centre.
  double extent = 0.0;
  for (const auto& p : polygon) extent = std::max(extent, (p - mean).squaredNorm());
  if (std::abs(twice_area) <= 1e-12 * std::max(extent, 1e-300)) return mean;
  return acc / (3.0 * twice_area);
}

Table Table::from_polygon(std::vector<Eigen::Vector2d> polygon, double height) {
  Table t;
  t.center = polygon_centroid(polygon);
  t.polygon = std::move(polygon);
  t.height = height;
  return t;
}

}  // namespace features
