#include "pgm/trw_s.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "enumerate.hpp"
#include "pgm/methods.hpp"

namespace pgm {
namespace {

TEST(PairwiseOnlyMethods, NameThemselvesAndTheFactorOnAHigherOrderModel) {
  FactorGraph g;
  g.add_variables(4, 2);
  g.add_pairwise(0, 3, Eigen::MatrixXd::Zero(2, 2));
  g.add_factor({1, 2, 3}, Eigen::ArrayXd::Zero(8));
  for (Method m : {Method::kTrwS, Method::kGraphCut, Method::kAlphaExpansion, Method::kAlphaBetaSwap}) {
    try {
      make_map_solver(m)->solve(g);
      ADD_FAILURE() << to_string(m) << " accepted a factor of arity 3";
    } catch (const ModelError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(to_string(m) + " ", 0), 0u) << what;
      EXPECT_NE(what.find("factor 1 (variables 1, 2, 3) has arity 3"), std::string::npos) << what;
      EXPECT_EQ(what.find("fast path"), std::string::npos) << what;
    }
  }
}

TEST(TrwS, BoundNeverExceedsTheOptimumOnLoopyModels) {
  std::mt19937 rng(61);
  for (int trial = 0; trial < 40; ++trial) {
    const int kind = trial % 4;
    FactorGraph g;
    if (kind == 0) g = testing::random_pairwise(9, 3, testing::grid_edges(3, 3), 2.0, rng);
    if (kind == 1) g = testing::random_pairwise(6, 3, testing::complete_edges(6), 2.0, rng);
    if (kind == 2) g = testing::random_potts(8, 4, testing::grid_edges(2, 4), 1.0, 2.0, rng);
    if (kind == 3) g = testing::random_pairwise(8, 2, testing::complete_edges(8), 3.0, rng);
    const auto exact = testing::enumerate(g);
    const MapResult r = TrwS().solve(g);
    ASSERT_TRUE(r.lower_bound.has_value());
    EXPECT_LE(*r.lower_bound, exact.min_energy + 1e-9) << "trial " << trial;
    EXPECT_GE(r.energy, exact.min_energy - 1e-9);
    EXPECT_NEAR(r.energy, g.energy(r.assignment), 1e-12);
  }
}

TEST(TrwS, IsExactOnTrees) {
  std::mt19937 rng(67);
  for (int trial = 0; trial < 40; ++trial) {
    const int kind = trial % 3;
    const int n = 8;
    testing::EdgeList edges = kind == 0   ? testing::chain_edges(n)
                              : kind == 1 ? testing::star_edges(n)
                                          : testing::random_tree_edges(n, rng);
    const FactorGraph g = testing::random_pairwise(n, 3, edges, 2.0, rng);
    const auto exact = testing::enumerate(g);
    TrwS::Options o;
    o.max_iterations = 500;
    o.tolerance = 1e-10;
    const MapResult r = TrwS(o).solve(g);
    EXPECT_NEAR(r.energy, exact.min_energy, 1e-9) << "trial " << trial;
    ASSERT_TRUE(r.lower_bound.has_value());
    // On a tree the decomposition's bound is the optimum once the messages
    // have converged: equal up to the round-off of sums of order 10.
    EXPECT_NEAR(*r.lower_bound, exact.min_energy, 1e-9) << "trial " << trial;
    EXPECT_TRUE(r.converged);
  }
}

TEST(TrwS, IsExactOnAForestWithIsolatedVariables) {
  std::mt19937 rng(71);
  FactorGraph g = testing::random_pairwise(7, 4, {{0, 3}, {3, 5}, {1, 6}}, 2.0, rng);
  const auto exact = testing::enumerate(g);
  const MapResult r = TrwS().solve(g);
  EXPECT_NEAR(r.energy, exact.min_energy, 1e-9);
  EXPECT_NEAR(*r.lower_bound, exact.min_energy, 1e-9);
}

TEST(TrwS, CertifiesOptimalityOnAttractiveBinaryModels) {
  // Binary submodular models have a tight LP relaxation; TRW-S closes the gap.
  std::mt19937 rng(73);
  for (int trial = 0; trial < 10; ++trial) {
    const FactorGraph g = testing::random_potts(9, 2, testing::grid_edges(3, 3), 1.0, 1.5, rng);
    const auto exact = testing::enumerate(g);
    TrwS::Options o;
    o.max_iterations = 1000;
    o.tolerance = 1e-9;
    const MapResult r = TrwS(o).solve(g);
    EXPECT_NEAR(r.energy, exact.min_energy, 1e-9);
    // Weak tree agreement on a binary model attains the LP bound
    // (Kolmogorov & Wainwright 2005), tight here: round-off only.
    EXPECT_NEAR(*r.lower_bound, exact.min_energy, 1e-9);
  }
}

TEST(TrwS, KeepsTheBoundValidWithZeroPotentials) {
  std::mt19937 rng(79);
  for (int trial = 0; trial < 10; ++trial) {
    FactorGraph g = testing::random_pairwise(6, 3, testing::complete_edges(6), 1.0, rng);
    Eigen::MatrixXd forbid = Eigen::MatrixXd::Zero(3, 3);
    forbid(0, 0) = forbid(1, 2) = -std::numeric_limits<double>::infinity();
    g.add_pairwise(0, 1, forbid);
    Eigen::ArrayXd u = Eigen::ArrayXd::Zero(3);
    u[2] = -std::numeric_limits<double>::infinity();
    g.add_unary(4, u);
    const auto exact = testing::enumerate(g);
    const MapResult r = TrwS().solve(g);
    EXPECT_TRUE(std::isfinite(r.energy));
    EXPECT_LE(*r.lower_bound, exact.min_energy + 1e-9);
    EXPECT_NE(r.assignment[4], 2);
  }
}

TEST(TrwS, ValidatesItsOptions) {
  TrwS::Options o;
  o.max_iterations = 0;
  EXPECT_THROW(TrwS{o}, OptionsError);
  o = {};
  o.tolerance = -1.0;
  EXPECT_THROW(TrwS{o}, OptionsError);
}

TEST(TrwS, StopsWhenTheCallbackSaysSo) {
  std::mt19937 rng(83);
  const FactorGraph g = testing::random_pairwise(9, 3, testing::grid_edges(3, 3), 2.0, rng);
  TrwS::Options o;
  o.tolerance = 0.0;
  o.callback = [](const IterationInfo& info) { return info.iteration < 3; };
  const MapResult r = TrwS(o).solve(g);
  EXPECT_LE(r.iterations, 3);
}

TEST(TrwS, RejectsFactorsOfHigherArity) {
  FactorGraph g;
  g.add_variables(3, 2);
  g.add_factor({0, 1, 2}, Eigen::ArrayXd::Zero(8));
  EXPECT_THROW(TrwS().solve(g), ModelError);
}

}  // namespace
}  // namespace pgm
