#include "anchoring/assignment.hpp"

#include <cmath>
#include <limits>

namespace anchoring {
namespace {

// Rows <= columns. Potentials u (rows) and v (columns), row_of_col[j] the row
// matched to column j (1-based, 0 = free); column 0 is the virtual start of
// each augmenting path.
std::vector<int> solve_wide(const Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows());
  const int m = static_cast<int>(a.cols());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<std::size_t>(n) + 1, 0.0);
  std::vector<double> v(static_cast<std::size_t>(m) + 1, 0.0);
  std::vector<int> row_of_col(static_cast<std::size_t>(m) + 1, 0);
  std::vector<int> way(static_cast<std::size_t>(m) + 1, 0);
  std::vector<double> min_slack(static_cast<std::size_t>(m) + 1);
  std::vector<char> used(static_cast<std::size_t>(m) + 1);
  for (int i = 1; i <= n; ++i) {
    row_of_col[0] = i;
    int j0 = 0;
    std::fill(min_slack.begin(), min_slack.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = row_of_col[static_cast<std::size_t>(j0)];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        const auto sj = static_cast<std::size_t>(j);
        if (used[sj]) continue;
        const double slack = a(i0 - 1, j - 1) - u[static_cast<std::size_t>(i0)] - v[sj];
        if (slack < min_slack[sj]) {
          min_slack[sj] = slack;
          way[sj] = j0;
        }
        if (min_slack[sj] < delta) {
          delta = min_slack[sj];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        const auto sj = static_cast<std::size_t>(j);
        if (used[sj]) {
          u[static_cast<std::size_t>(row_of_col[sj])] += delta;
          v[sj] -= delta;
        } else {
          min_slack[sj] -= delta;
        }
      }
      j0 = j1;
    } while (row_of_col[static_cast<std::size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      row_of_col[static_cast<std::size_t>(j0)] = row_of_col[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(static_cast<std::size_t>(n), -1);
  for (int j = 1; j <= m; ++j) {
    const int r = row_of_col[static_cast<std::size_t>(j)];
    if (r > 0) col_of_row[static_cast<std::size_t>(r - 1)] = j - 1;
  }
  return col_of_row;
}

}  // namespace

AssignmentResult solve_assignment(const Eigen::MatrixXd& cost) {
  for (Eigen::Index r = 0; r < cost.rows(); ++r) {
    for (Eigen::Index c = 0; c < cost.cols(); ++c) {
      if (!std::isfinite(cost(r, c))) {
        throw AssignmentError("assignment: cost(" + std::to_string(r) + ", " + std::to_string(c) + ") is not finite");
      }
    }
  }
  AssignmentResult result;
  result.column_of_row.assign(static_cast<std::size_t>(cost.rows()), -1);
  if (cost.rows() == 0 || cost.cols() == 0) return result;
  if (cost.rows() <= cost.cols()) {
    result.column_of_row = solve_wide(cost);
  } else {
    const std::vector<int> row_of_col = solve_wide(cost.transpose());
    for (std::size_t c = 0; c < row_of_col.size(); ++c) {
      result.column_of_row[static_cast<std::size_t>(row_of_col[c])] = static_cast<int>(c);
    }
  }
  for (std::size_t r = 0; r < result.column_of_row.size(); ++r) {
    const int c = result.column_of_row[r];
    if (c >= 0) result.cost += cost(static_cast<Eigen::Index>(r), c);
  }
  return result;
}

}  // namespace anchoring
