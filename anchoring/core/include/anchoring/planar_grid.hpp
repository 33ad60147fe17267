#pragma once
// Points of the horizontal plane bucketed in square cells, so that the pairs
// of points within a distance are found in time linear in the points plus
// the pairs, not in the number of all pairs. The frame pipeline uses it for
// the scene graph's context edges, the gating of new objects against
// untracked anchors, the drift estimate and the duplicate search.
//
// A grid is built with a cell side no smaller than the search radius divided
// by its reach (1 unless asked), so every point within the radius of a query
// lies in the (2 reach + 1)^2 cells around the query's cell; the caller still
// tests the exact distance of each candidate.
// Storage is kept from one build to the next: rebuilding a grid of the same
// size does not allocate.

#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace anchoring {

class PlanarGrid {
 public:
  /// Buckets `points` (the x and y of each) in cells of side at least
  /// `radius` / `reach` (> 0 or 0; 0 and non-finite radii use one cell side
  /// of 1 m, still exact since candidates are only a superset). Points with a
  /// non-finite coordinate are left out of every query. A query visits the
  /// (2 reach + 1)^2 cells around its own: with reach 2 the cells are half
  /// as wide and a query reads 6.25 instead of 9 squared radii of points.
  void build(std::span<const Eigen::Vector3d> points, double radius, int reach = 1);

  /// Calls `f(index)` for every point of the grid in the cells around
  /// `p`, in increasing index order within each cell and cells in a fixed
  /// order (not globally sorted). A superset of the points within the radius
  /// given to build().
  template <class F>
  void for_each_candidate(const Eigen::Vector3d& p, F&& f) const {
    if (!(std::isfinite(p.x()) && std::isfinite(p.y()))) return;
    const std::int64_t cx = cell_of(p.x());
    const std::int64_t cy = cell_of(p.y());
    for (std::int64_t dx = -reach_; dx <= reach_; ++dx) {
      // The three cells of one column are adjacent in the cell order.
      const auto [lo, hi] = range_of(cx + dx, cy - reach_, cy + reach_);
      for (std::size_t k = lo; k < hi; ++k) f(order_[k]);
    }
  }

  /// As for_each_candidate, calling `f(index, point)` with the point's
  /// coordinates from a copy kept in the grid's cell order, so that a query
  /// reads them in sequence instead of from all over the caller's array.
  template <class F>
  void for_each_candidate_point(const Eigen::Vector3d& p, F&& f) const {
    if (!(std::isfinite(p.x()) && std::isfinite(p.y()))) return;
    const std::int64_t cx = cell_of(p.x());
    const std::int64_t cy = cell_of(p.y());
    for (std::int64_t dx = -reach_; dx <= reach_; ++dx) {
      const auto [lo, hi] = range_of(cx + dx, cy - reach_, cy + reach_);
      for (std::size_t k = lo; k < hi; ++k) f(order_[k], ordered_[k]);
    }
  }

  /// How many points for_each_candidate(p) would visit (an upper bound on
  /// the points within the radius of p), without visiting them.
  std::size_t count_candidates(const Eigen::Vector3d& p) const {
    if (!(std::isfinite(p.x()) && std::isfinite(p.y()))) return 0;
    const std::int64_t cx = cell_of(p.x());
    const std::int64_t cy = cell_of(p.y());
    std::size_t count = 0;
    for (std::int64_t dx = -reach_; dx <= reach_; ++dx) {
      const auto [lo, hi] = range_of(cx + dx, cy - reach_, cy + reach_);
      count += hi - lo;
    }
    return count;
  }

  /// Indices of the grid's points within `radius` (horizontal distance
  /// <= radius) of `p`, sorted increasingly, into `out` (cleared first).
  void within(const Eigen::Vector3d& p, double radius, std::vector<int>& out) const;

 private:
  std::int64_t cell_of(double v) const;
  void copy_ordered();
  static std::uint64_t key(std::int64_t cx, std::int64_t cy);
  /// Positions in order_ of the points in column cx, rows cy0..cy1.
  std::pair<std::size_t, std::size_t> range_of(std::int64_t cx, std::int64_t cy0, std::int64_t cy1) const;

  double cell_ = 1.0;
  std::int64_t reach_ = 1;
  std::span<const Eigen::Vector3d> points_;
  std::vector<int> order_;                // point indices sorted by (cell, index), cells column by column
  std::vector<Eigen::Vector3d> ordered_;  // the points in the order of order_
  // Dense form, when the occupied cells' bounding box is small (the usual
  // case): the box's cells column by column, start_[c] the first entry of
  // cell c in order_ (one past the end at start_[cells]).
  bool dense_ = false;
  std::int64_t x0_ = 0, y0_ = 0, nx_ = 0, ny_ = 0;
  std::vector<std::int64_t> cell_index_;  // per point, its dense cell (-1: left out)
  std::vector<std::size_t> start_;
  // Sparse form otherwise: the sorted cell keys, one per entry of order_.
  std::vector<std::uint64_t> keys_;
  std::vector<std::pair<std::uint64_t, int>> scratch_;
};

/// The pairs (i, j), i < j, of `points` whose horizontal distance is
/// <= `radius`, sorted lexicographically, into `out` (cleared first). The
/// same pairs as the test of every pair, in the same order. `grid` is scratch
/// storage reused across calls.
void pairs_within(std::span<const Eigen::Vector3d> points, double radius, PlanarGrid& grid,
                  std::vector<std::pair<int, int>>& out);

}  // namespace anchoring
