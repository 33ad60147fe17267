#include "pgm/alpha_beta_swap.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "enumerate.hpp"

namespace pgm {
namespace {

// Lowest energy reachable from `x` by one swap move: for every pair of labels
// (alpha, beta), every relabelling of the variables labelled alpha or beta
// with alpha or beta.
double best_swap_move(const FactorGraph& g, const Assignment& x) {
  double best = std::numeric_limits<double>::infinity();
  const int n = g.num_variables();
  for (int alpha = 0; alpha < g.max_cardinality(); ++alpha) {
    for (int beta = alpha + 1; beta < g.max_cardinality(); ++beta) {
      std::vector<int> movable;
      for (int v = 0; v < n; ++v) {
        const int l = x[static_cast<std::size_t>(v)];
        if (l == alpha || l == beta) movable.push_back(v);
      }
      for (std::uint32_t mask = 0; mask < (1u << movable.size()); ++mask) {
        Assignment y = x;
        for (std::size_t k = 0; k < movable.size(); ++k) {
          y[static_cast<std::size_t>(movable[k])] = ((mask >> k) & 1u) ? beta : alpha;
        }
        best = std::min(best, g.energy(y));
      }
    }
  }
  return best;
}

// Random symmetric pairwise energies w * d(a, b) with d >= 0 and d(a, a) = 0:
// a semi-metric (the triangle inequality may fail).
FactorGraph random_semi_metric(int n, int k, const testing::EdgeList& edges, std::mt19937& rng) {
  FactorGraph g = testing::random_pairwise(n, k, {}, 1.5, rng);
  std::uniform_real_distribution<double> u(0.0, 2.0);
  for (const auto& [i, j] : edges) {
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(k, k);
    for (int a = 0; a < k; ++a) {
      for (int b = a + 1; b < k; ++b) d(a, b) = d(b, a) = u(rng);
    }
    g.add_pairwise(i, j, -d);
  }
  return g;
}

TEST(AlphaBetaSwap, ReachesALocalOptimumOfSwapMovesOnPottsModels) {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 20; ++trial) {
    const FactorGraph g = testing::random_potts(8, 3, testing::grid_edges(2, 4), 1.0, 2.0, rng);
    const GraphCutResult r = AlphaBetaSwap().run(g);
    ASSERT_TRUE(r.converged);
    EXPECT_EQ(r.truncated_terms, 0);
    EXPECT_GE(best_swap_move(g, r.assignment), r.energy - 1e-9) << "trial " << trial;
    EXPECT_NEAR(r.energy, g.energy(r.assignment), 1e-12);
  }
}

TEST(AlphaBetaSwap, ReachesALocalOptimumOfSwapMovesOnSemiMetricModels) {
  std::mt19937 rng(43);
  for (int trial = 0; trial < 20; ++trial) {
    const FactorGraph g = random_semi_metric(7, 4, testing::complete_edges(7), rng);
    const GraphCutResult r = AlphaBetaSwap().run(g);
    ASSERT_TRUE(r.converged);
    EXPECT_EQ(r.truncated_terms, 0);
    EXPECT_GE(best_swap_move(g, r.assignment), r.energy - 1e-9) << "trial " << trial;
    EXPECT_GE(r.energy, testing::enumerate(g).min_energy - 1e-9);
  }
}

TEST(AlphaBetaSwap, IsExactOnBinaryPottsModels) {
  // With two labels a single swap move is the whole labelling space.
  std::mt19937 rng(47);
  for (int trial = 0; trial < 10; ++trial) {
    const FactorGraph g = testing::random_potts(9, 2, testing::grid_edges(3, 3), 1.0, 2.0, rng);
    EXPECT_NEAR(AlphaBetaSwap().run(g).energy, testing::enumerate(g).min_energy, 1e-9);
  }
}

TEST(AlphaBetaSwap, NeverIncreasesTheEnergyOnOtherTerms) {
  std::mt19937 rng(53);
  int truncated = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const FactorGraph g = testing::random_pairwise(8, 3, testing::grid_edges(2, 4), 1.0, rng);
    Assignment start(8);
    for (int v = 0; v < 8; ++v) {
      Eigen::Index best = 0;
      g.factor(v).log_table().maxCoeff(&best);
      start[static_cast<std::size_t>(v)] = static_cast<int>(best);
    }
    const GraphCutResult r = AlphaBetaSwap().run(g);
    EXPECT_LE(r.energy, g.energy(start) + 1e-12);
    truncated += r.truncated_terms;
  }
  EXPECT_GT(truncated, 0);

  AlphaBetaSwap::Options strict;
  strict.non_submodular = NonSubmodular::kReject;
  bool threw = false;
  for (int trial = 0; trial < 20 && !threw; ++trial) {
    const FactorGraph g = testing::random_pairwise(8, 3, testing::grid_edges(2, 4), 1.0, rng);
    try {
      AlphaBetaSwap(strict).run(g);
    } catch (const ModelError&) {
      threw = true;
    }
  }
  EXPECT_TRUE(threw);
}

TEST(AlphaBetaSwap, ValidatesItsOptions) {
  AlphaBetaSwap::Options o;
  o.max_sweeps = -1;
  EXPECT_THROW(AlphaBetaSwap{o}, OptionsError);
}

}  // namespace
}  // namespace pgm
