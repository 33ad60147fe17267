#include "anchoring/planar_grid.hpp"

#include <algorithm>
#include <limits>

namespace anchoring {
namespace {

constexpr std::int64_t kCellLimit = std::int64_t{1} << 30;
constexpr std::int64_t kCellOffset = std::int64_t{1} << 31;

}  // namespace

std::int64_t PlanarGrid::cell_of(double v) const {
  const double c = std::floor(v / cell_);
  if (c < static_cast<double>(-kCellLimit)) return -kCellLimit;
  if (c > static_cast<double>(kCellLimit)) return kCellLimit;
  return static_cast<std::int64_t>(c);
}

std::uint64_t PlanarGrid::key(std::int64_t cx, std::int64_t cy) {
  return (static_cast<std::uint64_t>(cx + kCellOffset) << 32) | static_cast<std::uint64_t>(cy + kCellOffset);
}

void PlanarGrid::build(std::span<const Eigen::Vector3d> points, double radius, int reach) {
  reach_ = std::max(1, reach);
  // A side slightly above radius / reach: two points within the radius then
  // differ by at most `reach` cells in x and in y despite the rounding of
  // v / cell.
  double side = radius > 0.0 && std::isfinite(radius) ? radius / static_cast<double>(reach_) * (1.0 + 1e-6) : 1.0;
  points_ = points;
  // The points' bounding box.
  double bx0 = std::numeric_limits<double>::infinity(), by0 = bx0;
  double bx1 = -bx0, by1 = -bx0;
  std::size_t finite = 0;
  for (const Eigen::Vector3d& p : points) {
    if (!(std::isfinite(p.x()) && std::isfinite(p.y()))) continue;
    bx0 = std::min(bx0, p.x());
    bx1 = std::max(bx1, p.x());
    by0 = std::min(by0, p.y());
    by1 = std::max(by1, p.y());
    ++finite;
  }
  // The dense form needs at most a few cells per point. When the radius
  // would give more, larger cells (at most 8 radii: a query then sees a few
  // times more candidates) keep it dense; beyond that, the sparse form.
  const auto limit = static_cast<double>(4 * finite + 64);
  auto cells = [&](double c) {
    return (std::floor(bx1 / c) - std::floor(bx0 / c) + 1.0) * (std::floor(by1 / c) - std::floor(by0 / c) + 1.0);
  };
  // Finer cells pay only where the points are dense enough to fill them;
  // otherwise the grid falls back to cells of one radius.
  if (reach_ > 1 && finite > 0 && cells(side) > limit) {
    reach_ = 1;
    side = radius > 0.0 && std::isfinite(radius) ? radius * (1.0 + 1e-6) : 1.0;
  }
  cell_ = side;
  while (finite > 0 && cells(cell_) > limit && cell_ * 1.5 <= 8.0 * side) cell_ *= 1.5;
  dense_ = finite == 0 || cells(cell_) <= limit;
  if (!dense_) cell_ = side;
  const std::int64_t x0 = finite == 0 ? 0 : cell_of(bx0), x1 = finite == 0 ? 0 : cell_of(bx1);
  const std::int64_t y0 = finite == 0 ? 0 : cell_of(by0), y1 = finite == 0 ? 0 : cell_of(by1);
  if (dense_) {
    // A counting sort of the points by cell: indices stay increasing within
    // each cell.
    x0_ = finite == 0 ? 0 : x0;
    y0_ = finite == 0 ? 0 : y0;
    nx_ = finite == 0 ? 0 : x1 - x0 + 1;
    ny_ = finite == 0 ? 0 : y1 - y0 + 1;
    start_.assign(static_cast<std::size_t>(nx_ * ny_) + 1, 0);
    cell_index_.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d& p = points[i];
      if (!(std::isfinite(p.x()) && std::isfinite(p.y()))) {
        cell_index_[i] = -1;
        continue;
      }
      const std::int64_t c = (cell_of(p.x()) - x0_) * ny_ + (cell_of(p.y()) - y0_);
      cell_index_[i] = c;
      ++start_[static_cast<std::size_t>(c) + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(finite);
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (cell_index_[i] < 0) continue;
      order_[start_[static_cast<std::size_t>(cell_index_[i])]++] = static_cast<int>(i);
    }
    // Each start_[c] now holds the end of cell c: shift back by one cell.
    for (std::size_t c = start_.size() - 1; c > 0; --c) start_[c] = start_[c - 1];
    start_[0] = 0;
    copy_ordered();
    return;
  }
  scratch_.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    if (!(std::isfinite(p.x()) && std::isfinite(p.y()))) continue;
    scratch_.emplace_back(key(cell_of(p.x()), cell_of(p.y())), static_cast<int>(i));
  }
  std::sort(scratch_.begin(), scratch_.end());
  keys_.resize(scratch_.size());
  order_.resize(scratch_.size());
  for (std::size_t k = 0; k < scratch_.size(); ++k) {
    keys_[k] = scratch_[k].first;
    order_[k] = scratch_[k].second;
  }
  copy_ordered();
}

void PlanarGrid::copy_ordered() {
  ordered_.resize(order_.size());
  for (std::size_t k = 0; k < order_.size(); ++k) ordered_[k] = points_[static_cast<std::size_t>(order_[k])];
}

std::pair<std::size_t, std::size_t> PlanarGrid::range_of(std::int64_t cx, std::int64_t cy0, std::int64_t cy1) const {
  if (dense_) {
    const std::int64_t x = cx - x0_;
    if (x < 0 || x >= nx_) return {0, 0};
    const std::int64_t lo = std::max<std::int64_t>(cy0 - y0_, 0);
    const std::int64_t hi = std::min<std::int64_t>(cy1 - y0_, ny_ - 1);
    if (lo > hi) return {0, 0};
    return {start_[static_cast<std::size_t>(x * ny_ + lo)], start_[static_cast<std::size_t>(x * ny_ + hi + 1)]};
  }
  const auto lo = std::lower_bound(keys_.begin(), keys_.end(), key(cx, cy0));
  const auto hi = std::upper_bound(lo, keys_.end(), key(cx, cy1));
  return {static_cast<std::size_t>(lo - keys_.begin()), static_cast<std::size_t>(hi - keys_.begin())};
}

void PlanarGrid::within(const Eigen::Vector3d& p, double radius, std::vector<int>& out) const {
  out.clear();
  const double r2 = radius * radius;
  for_each_candidate_point(p, [&](int j, const Eigen::Vector3d& q) {
    if ((q.head<2>() - p.head<2>()).squaredNorm() <= r2) out.push_back(j);
  });
  std::sort(out.begin(), out.end());
}

void pairs_within(std::span<const Eigen::Vector3d> points, double radius, PlanarGrid& grid,
                  std::vector<std::pair<int, int>>& out) {
  out.clear();
  grid.build(points, radius);
  const double r2 = radius * radius;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t first = out.size();
    const Eigen::Vector3d& p = points[i];
    grid.for_each_candidate_point(p, [&](int j, const Eigen::Vector3d& q) {
      if (j > static_cast<int>(i) && (q.head<2>() - p.head<2>()).squaredNorm() <= r2) {
        out.emplace_back(static_cast<int>(i), j);
      }
    });
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
  }
}

}  // namespace anchoring
