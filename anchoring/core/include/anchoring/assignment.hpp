#pragma once
// The linear assignment problem on a rectangular cost matrix, solved by the
// Hungarian method (Kuhn-Munkres with the shortest-augmenting-path
// improvement of Edmonds and Karp, O(n^2 m) for n <= m), as used by
// Algorithm 1 of the paper.

#include <stdexcept>
#include <vector>

#include <Eigen/Core>

namespace anchoring {

/// Thrown for a cost matrix with NaN or infinite entries.
class AssignmentError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct AssignmentResult {
  /// Column assigned to each row, -1 for rows left unassigned (only when there
  /// are more rows than columns).
  std::vector<int> column_of_row;
  /// Sum of the costs of the assigned pairs (minimal over all assignments
  /// that assign min(rows, cols) pairs).
  double cost = 0.0;
};

/// Minimum-cost assignment of min(rows, cols) distinct row-column pairs.
/// Either dimension may be zero. Throws AssignmentError on a non-finite cost.
AssignmentResult solve_assignment(const Eigen::MatrixXd& cost);

}  // namespace anchoring
