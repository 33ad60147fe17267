#include "pgm/graph_cut.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "enumerate.hpp"

namespace pgm {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// Random binary model whose pairwise terms are submodular in energy:
// E(0,0) + E(1,1) <= E(0,1) + E(1,0).
FactorGraph random_submodular(int n, const testing::EdgeList& edges, std::mt19937& rng) {
  FactorGraph g = testing::random_pairwise(n, 2, {}, 2.0, rng);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::uniform_real_distribution<double> extra(0.0, 2.0);
  for (const auto& [i, j] : edges) {
    Eigen::MatrixXd e(2, 2);
    e << u(rng), u(rng), u(rng), 0.0;
    // Choose E(1,1) so that the term is submodular with a random margin.
    e(1, 1) = e(0, 1) + e(1, 0) - e(0, 0) - extra(rng);
    g.add_pairwise(i, j, -e);
  }
  return g;
}

TEST(GraphCut, IsExactOnRandomBinarySubmodularModels) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const auto edges = trial % 2 == 0 ? testing::grid_edges(3, 3) : testing::complete_edges(7);
    const int n = trial % 2 == 0 ? 9 : 7;
    const FactorGraph g = random_submodular(n, edges, rng);
    const auto exact = testing::enumerate(g);
    const GraphCutResult r = GraphCut().run(g);
    EXPECT_NEAR(r.energy, exact.min_energy, 1e-9) << "trial " << trial;
    EXPECT_NEAR(r.energy, g.energy(r.assignment), 1e-12);
    ASSERT_TRUE(r.lower_bound.has_value());
    EXPECT_NEAR(*r.lower_bound, exact.min_energy, 1e-9);
    EXPECT_LE(*r.lower_bound, r.energy);
    EXPECT_EQ(r.truncated_terms, 0);
    EXPECT_TRUE(r.converged);
  }
}

TEST(GraphCut, HandlesZeroPotentialsWithoutOverflow) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    FactorGraph g = random_submodular(8, testing::grid_edges(2, 4), rng);
    // Forbid label 1 of variable 0 outright and disagreement on one edge
    // (both keep the model submodular).
    Eigen::ArrayXd forbid(2);
    forbid << 0.0, kNegInf;
    g.add_unary(0, forbid);
    Eigen::MatrixXd agree(2, 2);
    agree << 0.0, kNegInf, kNegInf, 0.0;
    g.add_pairwise(2, 3, agree);
    const auto exact = testing::enumerate(g);
    ASSERT_TRUE(std::isfinite(exact.min_energy));
    const GraphCutResult r = GraphCut().run(g);
    EXPECT_NEAR(r.energy, exact.min_energy, 1e-9);
    EXPECT_EQ(r.assignment[0], 0);
    EXPECT_EQ(r.assignment[2], r.assignment[3]);
  }
}

TEST(GraphCut, ReportsInfiniteEnergyWhenNothingIsPossible) {
  FactorGraph g;
  g.add_variables(2, 2);
  Eigen::ArrayXd only0(2), only1(2);
  only0 << 0.0, kNegInf;
  only1 << kNegInf, 0.0;
  g.add_unary(0, only0);
  g.add_unary(1, only1);
  Eigen::MatrixXd agree(2, 2);
  agree << 0.0, kNegInf, kNegInf, 0.0;
  g.add_pairwise(0, 1, agree);
  const GraphCutResult r = GraphCut().run(g);
  EXPECT_EQ(r.energy, std::numeric_limits<double>::infinity());
  ASSERT_TRUE(r.lower_bound.has_value());
  EXPECT_TRUE(std::isfinite(*r.lower_bound));
}

TEST(GraphCut, TreatsSingleLabelVariablesAsFixed) {
  FactorGraph g;
  g.add_variables(3, 2);
  g.add_variable(1);
  for (int v = 0; v < 3; ++v) g.add_unary(v, Eigen::ArrayXd::Random(2));
  Eigen::MatrixXd potts(2, 2);
  potts << 0.0, -1.0, -1.0, 0.0;
  g.add_pairwise(0, 1, potts);
  g.add_pairwise(1, 2, potts);
  g.add_pairwise(2, 3, Eigen::MatrixXd::Constant(2, 1, 0.5) + Eigen::MatrixXd::Random(2, 1));
  const auto exact = testing::enumerate(g);
  const GraphCutResult r = GraphCut().run(g);
  EXPECT_NEAR(r.energy, exact.min_energy, 1e-9);
  EXPECT_EQ(r.assignment[3], 0);
}

TEST(GraphCut, TruncatesAndReportsNonSubmodularTerms) {
  FactorGraph g;
  g.add_variables(2, 2);
  // Energy favours disagreement: E(0,0) + E(1,1) = 2 > E(0,1) + E(1,0) = 0.
  Eigen::MatrixXd anti(2, 2);
  anti << -1.0, 0.0, 0.0, -1.0;
  g.add_pairwise(0, 1, anti);
  GraphCut::Options truncate;
  truncate.non_submodular = NonSubmodular::kTruncate;
  const GraphCutResult r = GraphCut(truncate).run(g);
  EXPECT_EQ(r.truncated_terms, 1);
  EXPECT_DOUBLE_EQ(r.max_truncation, 2.0);
  EXPECT_FALSE(r.lower_bound.has_value());
  EXPECT_FALSE(r.converged);
  EXPECT_NEAR(r.energy, g.energy(r.assignment), 1e-12);

  GraphCut::Options strict;
  strict.non_submodular = NonSubmodular::kReject;
  EXPECT_THROW(GraphCut(strict).run(g), ModelError);
}

// A strongly frustrated Ising model: random couplings of either sign on a
// complete graph, so that many terms are not submodular.
FactorGraph frustrated_ising(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> field(-0.5, 0.5);
  std::uniform_real_distribution<double> coupling(-3.0, 3.0);
  FactorGraph g;
  g.add_variables(n, 2);
  for (int v = 0; v < n; ++v) {
    Eigen::ArrayXd u(2);
    u << 0.0, field(rng);
    g.add_unary(v, u);
  }
  for (const auto& [i, j] : testing::complete_edges(n)) {
    const double w = coupling(rng);
    Eigen::MatrixXd t(2, 2);
    t << w, -w, -w, w;
    g.add_pairwise(i, j, t);
  }
  return g;
}

TEST(GraphCut, RefusesNonSubmodularModelsByDefault) {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 10; ++trial) {
    const FactorGraph g = frustrated_ising(8, rng);
    try {
      const GraphCutResult r = GraphCut().run(g);
      ADD_FAILURE() << "trial " << trial << ": a non-submodular model gave energy " << r.energy
                    << " against the optimum " << testing::enumerate(g).min_energy;
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find("not submodular"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("edge"), std::string::npos) << e.what();
    }
  }
}

TEST(GraphCut, ClaimsNothingWhenItTruncates) {
  std::mt19937 rng(43);
  GraphCut::Options truncate;
  truncate.non_submodular = NonSubmodular::kTruncate;
  int worse = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const FactorGraph g = frustrated_ising(8, rng);
    const auto exact = testing::enumerate(g);
    const GraphCutResult r = GraphCut(truncate).run(g);
    EXPECT_GT(r.truncated_terms, 0);
    EXPECT_FALSE(r.converged) << "a truncated cut reported as converged";
    EXPECT_FALSE(r.lower_bound.has_value()) << "a truncated cut reported a bound";
    EXPECT_GE(r.energy, exact.min_energy - 1e-9);
    if (r.energy > exact.min_energy + 1e-9) ++worse;
  }
  // Truncation does lose the optimum here, which is why it is not the default.
  EXPECT_GT(worse, 0);
}

TEST(GraphCut, AcceptsSubmodularTermsThatRoundingPutsOnTheBoundary) {
  // Modular terms E(a, b) = w_i a + w_j b written as tables: E(0,0) + E(1,1)
  // equals E(0,1) + E(1,0) exactly, but the computed sums differ by a
  // rounding error in about half of the draws.
  std::mt19937 rng(47);
  std::uniform_real_distribution<double> w(-3.0, 3.0);
  for (int trial = 0; trial < 40; ++trial) {
    FactorGraph g = testing::random_pairwise(6, 2, {}, 1.0, rng);
    for (const auto& [i, j] : testing::chain_edges(6)) {
      const double wi = w(rng), wj = w(rng), c = w(rng);
      Eigen::MatrixXd t(2, 2);
      t << -c, -(c + wj), -(c + wi), -(c + wi + wj);
      g.add_pairwise(i, j, t);
    }
    const auto exact = testing::enumerate(g);
    GraphCutResult r;
    ASSERT_NO_THROW(r = GraphCut().run(g)) << "trial " << trial;
    EXPECT_EQ(r.truncated_terms, 0);
    EXPECT_NEAR(r.energy, exact.min_energy, 1e-9);
  }
}

TEST(GraphCut, RejectsVariablesWithMoreThanTwoLabels) {
  FactorGraph g;
  g.add_variables(2, 3);
  g.add_pairwise(0, 1, Eigen::MatrixXd::Zero(3, 3));
  EXPECT_THROW(GraphCut().solve(g), ModelError);
}

}  // namespace
}  // namespace pgm

namespace pgm {
namespace {

TEST(GraphCut, ParsesTheNamesOfTheNonSubmodularTreatments) {
  for (auto t : {NonSubmodular::kTruncate, NonSubmodular::kReject}) {
    EXPECT_EQ(parse_non_submodular(to_string(t)), t);
  }
  EXPECT_THROW(parse_non_submodular("ignore"), OptionsError);
}

}  // namespace
}  // namespace pgm
