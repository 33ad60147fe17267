#include "anchoring/assignment.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

namespace anchoring {
namespace {

// Minimum over every assignment of min(rows, cols) distinct pairs, by
// enumerating the permutations of the larger side.
double brute_force_cost(const Eigen::MatrixXd& c) {
  const int n = static_cast<int>(c.rows());
  const int m = static_cast<int>(c.cols());
  if (n == 0 || m == 0) return 0.0;
  const bool wide = n <= m;
  const int small = wide ? n : m;
  const int large = wide ? m : n;
  std::vector<int> perm(static_cast<std::size_t>(large));
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double sum = 0.0;
    for (int k = 0; k < small; ++k) {
      sum += wide ? c(k, perm[static_cast<std::size_t>(k)]) : c(perm[static_cast<std::size_t>(k)], k);
    }
    best = std::min(best, sum);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

void expect_valid(const Eigen::MatrixXd& c, const AssignmentResult& r) {
  ASSERT_EQ(r.column_of_row.size(), static_cast<std::size_t>(c.rows()));
  std::vector<int> seen(static_cast<std::size_t>(c.cols()), 0);
  int assigned = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < r.column_of_row.size(); ++i) {
    const int j = r.column_of_row[i];
    if (j < 0) continue;
    ASSERT_LT(j, c.cols());
    EXPECT_EQ(seen[static_cast<std::size_t>(j)]++, 0) << "column used twice";
    ++assigned;
    sum += c(static_cast<Eigen::Index>(i), j);
  }
  EXPECT_EQ(assigned, std::min(c.rows(), c.cols()));
  EXPECT_NEAR(sum, r.cost, 1e-12);
}

TEST(Assignment, MatchesBruteForceOnRandomRectangularMatrices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> value(-2.0, 2.0);
  for (int n = 0; n <= 6; ++n) {
    for (int m = 0; m <= 6; ++m) {
      for (int trial = 0; trial < 8; ++trial) {
        Eigen::MatrixXd c(n, m);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < m; ++j) c(i, j) = value(rng);
        const AssignmentResult r = solve_assignment(c);
        expect_valid(c, r);
        EXPECT_NEAR(r.cost, brute_force_cost(c), 1e-9) << n << " x " << m;
      }
    }
  }
}

TEST(Assignment, HandlesTiesAndIntegerCosts) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> value(0, 3);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::MatrixXd c(4, 5);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 5; ++j) c(i, j) = value(rng);
    const AssignmentResult r = solve_assignment(c);
    expect_valid(c, r);
    EXPECT_DOUBLE_EQ(r.cost, brute_force_cost(c));
  }
}

TEST(Assignment, PicksTheKnownOptimumOfAClassicExample) {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3, 2, 0, 5, 3, 2, 2;
  const AssignmentResult r = solve_assignment(c);
  EXPECT_EQ(r.column_of_row, (std::vector<int>{1, 0, 2}));
  EXPECT_DOUBLE_EQ(r.cost, 5.0);
}

TEST(Assignment, LeavesSurplusRowsUnassigned) {
  Eigen::MatrixXd c(3, 1);
  c << 5, -1, 2;
  const AssignmentResult r = solve_assignment(c);
  EXPECT_EQ(r.column_of_row, (std::vector<int>{-1, 0, -1}));
}

TEST(Assignment, RejectsNonFiniteCosts) {
  Eigen::MatrixXd c(2, 2);
  c << 1, std::numeric_limits<double>::quiet_NaN(), 0, 1;
  EXPECT_THROW(solve_assignment(c), AssignmentError);
}

}  // namespace
}  // namespace anchoring
