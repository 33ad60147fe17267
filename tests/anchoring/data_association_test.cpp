#include "anchoring/data_association.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "pgm/inference.hpp"

namespace anchoring {
namespace {

// Algorithm 1 by exhaustive search: the assignment of min(n, m) pairs with the
// least total similarity, then the threshold 0 per pair.
std::vector<int> brute_force_association(const Eigen::MatrixXd& s) {
  const int n = static_cast<int>(s.rows());
  const int m = static_cast<int>(s.cols());
  std::vector<int> best(static_cast<std::size_t>(n), -1);
  if (n == 0 || m == 0) return best;
  double best_cost = std::numeric_limits<double>::infinity();
  // Every injective map of rows to columns (or of columns to rows when there
  // are fewer columns), via permutations of the larger side.
  const bool wide = n <= m;
  std::vector<int> perm(static_cast<std::size_t>(wide ? m : n));
  std::iota(perm.begin(), perm.end(), 0);
  do {
    std::vector<int> a(static_cast<std::size_t>(n), -1);
    double cost = 0.0;
    if (wide) {
      for (int i = 0; i < n; ++i) a[static_cast<std::size_t>(i)] = perm[static_cast<std::size_t>(i)];
    } else {
      for (int j = 0; j < m; ++j) a[static_cast<std::size_t>(perm[static_cast<std::size_t>(j)])] = j;
    }
    for (int i = 0; i < n; ++i)
      if (a[static_cast<std::size_t>(i)] >= 0) cost += s(i, a[static_cast<std::size_t>(i)]);
    if (cost < best_cost) {
      best_cost = cost;
      best = a;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  for (int i = 0; i < n; ++i) {
    const int j = best[static_cast<std::size_t>(i)];
    if (j >= 0 && !(s(i, j) < 0.0)) best[static_cast<std::size_t>(i)] = -1;
  }
  return best;
}

TEST(DataAssociation, Algorithm1MatchesExhaustiveSearch) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> value(-1.5, 1.0);
  for (int n = 0; n <= 5; ++n) {
    for (int m = 0; m <= 5; ++m) {
      for (int trial = 0; trial < 10; ++trial) {
        Eigen::MatrixXd s(n, m);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < m; ++j) s(i, j) = value(rng);
        const AssociationResult r = associate(s);
        EXPECT_EQ(r.anchor_of_object, brute_force_association(s)) << n << " x " << m;
      }
    }
  }
}

TEST(DataAssociation, AssignedPairAtOrAboveThresholdDiscoversANewAnchor) {
  Eigen::MatrixXd s(2, 1);
  s << 0.0, 0.3;
  const AssociationResult r = associate(s);
  EXPECT_EQ(r.anchor_of_object, (std::vector<int>{-1, -1}));
  EXPECT_EQ(r.proposed_anchor_of_object[0], 0);  // the cheaper row got the anchor
  EXPECT_DOUBLE_EQ(r.similarity_of_object[0], 0.0);
  EXPECT_TRUE(std::isnan(r.similarity_of_object[1]));
}

TEST(DataAssociation, NoAnchorsMeansEveryObjectIsDiscovered) {
  const AssociationResult r = associate(Eigen::MatrixXd(3, 0));
  EXPECT_EQ(r.anchor_of_object, (std::vector<int>{-1, -1, -1}));
}

// Fig. 6: greedy nearest neighbour in object order can miss the jointly best
// assignment that the Hungarian method finds.
TEST(DataAssociation, NearestNeighbourIsGreedyWhereHungarianIsOptimal) {
  Eigen::MatrixXd s(2, 2);
  s << -0.6, -0.5, -0.9, 0.5;
  const AssociationResult gnn = associate(s);
  EXPECT_EQ(gnn.anchor_of_object, (std::vector<int>{1, 0}));
  AssociationOptions nn;
  nn.method = AssociationMethod::kNearestNeighbour;
  const AssociationResult greedy = associate(s, nn);
  EXPECT_EQ(greedy.anchor_of_object, (std::vector<int>{0, -1}));
  EXPECT_EQ(greedy.proposed_anchor_of_object, (std::vector<int>{0, 1}));
}

TEST(DataAssociation, NearestNeighbourLeavesRejectedAnchorsFree) {
  Eigen::MatrixXd s(2, 1);
  s << 0.2, -0.4;
  AssociationOptions nn;
  nn.method = AssociationMethod::kNearestNeighbour;
  EXPECT_EQ(associate(s, nn).anchor_of_object, (std::vector<int>{-1, 0}));
}

TEST(DataAssociation, GatingKeepsAnchorsNearAnyObject) {
  const std::vector<Eigen::Vector3d> objects{{0, 0, 0}, {2, 0, 0}};
  const std::vector<Eigen::Vector3d> anchors{{0.3, 0, 0}, {1.0, 0, 0}, {2, 0.4, 0}};
  EXPECT_EQ(gate_anchors(objects, anchors, 0.5), (std::vector<int>{0, 2}));
  EXPECT_EQ(gate_anchors(objects, anchors, std::numeric_limits<double>::infinity()), (std::vector<int>{0, 1, 2}));
}

TEST(DataAssociation, MethodNamesRoundTrip) {
  for (auto m : {AssociationMethod::kHungarian, AssociationMethod::kNearestNeighbour}) {
    EXPECT_EQ(parse_association_method(to_string(m)), m);
  }
  EXPECT_THROW(parse_association_method("greedy"), pgm::OptionsError);
}

}  // namespace
}  // namespace anchoring
