#include "pgm/alpha_expansion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "enumerate.hpp"

namespace pgm {
namespace {

// Every expansion move from `x`: each label alpha, each subset of variables
// switching to it. Returns the lowest energy reachable in one move.
double best_expansion_move(const FactorGraph& g, const Assignment& x) {
  double best = std::numeric_limits<double>::infinity();
  const int n = g.num_variables();
  for (int alpha = 0; alpha < g.max_cardinality(); ++alpha) {
    for (std::uint32_t mask = 0; mask < (1u << n); ++mask) {
      Assignment y = x;
      for (int v = 0; v < n; ++v) {
        if ((mask >> v) & 1u) y[static_cast<std::size_t>(v)] = alpha;
      }
      best = std::min(best, g.energy(y));
    }
  }
  return best;
}

TEST(AlphaExpansion, StaysWithinFactorTwoOfTheOptimumOnPottsModels) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    const bool grid = trial % 2 == 0;
    const int n = grid ? 9 : 6;
    const auto edges = grid ? testing::grid_edges(3, 3) : testing::complete_edges(6);
    const FactorGraph g = testing::random_potts(n, 3, edges, 1.0, 2.0, rng);
    const auto exact = testing::enumerate(g);
    const GraphCutResult r = AlphaExpansion().run(g);
    const auto [eu, ep] = testing::unary_and_pairwise_energy(g, exact.argmin);
    // Boykov et al. 2001, Theorem 6.1 with c = 1 for Potts terms.
    EXPECT_LE(r.energy, eu + 2.0 * ep + 1e-9) << "trial " << trial;
    EXPECT_GE(r.energy, exact.min_energy - 1e-9);
    EXPECT_EQ(r.truncated_terms, 0);
    EXPECT_TRUE(r.converged);
  }
}

TEST(AlphaExpansion, BoundHoldsWithTheMetricRatioForGeneralisedPotts) {
  // Pairwise energy w * d(a, b) with d(a, b) in {1, 2} off the diagonal: a
  // metric with c = 2.
  std::mt19937 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    FactorGraph g = testing::random_potts(8, 3, {}, 1.5, 0.0, rng);
    std::uniform_real_distribution<double> w(0.0, 1.5);
    for (const auto& [i, j] : testing::grid_edges(2, 4)) {
      Eigen::MatrixXd d(3, 3);
      d << 0, 1, 2, 1, 0, 1, 2, 1, 0;
      g.add_pairwise(i, j, -w(rng) * d);
    }
    const auto exact = testing::enumerate(g);
    const GraphCutResult r = AlphaExpansion().run(g);
    const auto [eu, ep] = testing::unary_and_pairwise_energy(g, exact.argmin);
    EXPECT_LE(r.energy, eu + 2.0 * 2.0 * ep + 1e-9);
    EXPECT_EQ(r.truncated_terms, 0);
  }
}

TEST(AlphaExpansion, ConvergesToALocalOptimumOfExpansionMoves) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 15; ++trial) {
    const FactorGraph g = testing::random_potts(7, 3, testing::complete_edges(7), 1.0, 1.0, rng);
    const GraphCutResult r = AlphaExpansion().run(g);
    ASSERT_TRUE(r.converged);
    EXPECT_GE(best_expansion_move(g, r.assignment), r.energy - 1e-9) << "trial " << trial;
  }
}

TEST(AlphaExpansion, NeverIncreasesTheEnergyOnNonMetricTerms) {
  std::mt19937 rng(29);
  int truncated = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const FactorGraph g = testing::random_pairwise(8, 3, testing::grid_edges(2, 4), 1.0, rng);
    // The solver starts from the labelling minimising each unary energy.
    Assignment start(8);
    for (int v = 0; v < 8; ++v) {
      const auto& t = g.factor(v).log_table();
      Eigen::Index best = 0;
      t.maxCoeff(&best);
      start[static_cast<std::size_t>(v)] = static_cast<int>(best);
    }
    const GraphCutResult r = AlphaExpansion().run(g);
    EXPECT_LE(r.energy, g.energy(start) + 1e-12);
    EXPECT_NEAR(r.energy, g.energy(r.assignment), 1e-12);
    truncated += r.truncated_terms;
  }
  EXPECT_GT(truncated, 0);
}

TEST(AlphaExpansion, RejectsNonMetricTermsWhenAskedTo) {
  FactorGraph g;
  g.add_variables(2, 3);
  Eigen::MatrixXd anti = Eigen::MatrixXd::Zero(3, 3);
  anti.diagonal().setConstant(-5.0);  // equal labels cost 5: not a metric
  g.add_pairwise(0, 1, anti);
  Eigen::ArrayXd u(3);
  u << 0.0, -1.0, -2.0;
  g.add_unary(0, u);
  g.add_unary(1, u.reverse());
  AlphaExpansion::Options o;
  o.non_submodular = NonSubmodular::kReject;
  EXPECT_THROW(AlphaExpansion(o).run(g), ModelError);
}

TEST(AlphaExpansion, RejectAcceptsTruncatedLinearMetricsDespiteRounding) {
  // V(a, b) = w * min(|p_a - p_b|, T) for labels at positions p_a = a * h is a
  // metric, but V(a, c) + V(c, b) and V(a, b) are rounded differently: the
  // check must allow for that.
  std::mt19937 rng(53);
  std::uniform_real_distribution<double> w(0.1, 2.0);
  std::uniform_real_distribution<double> step(0.05, 0.5);
  AlphaExpansion::Options strict;
  strict.non_submodular = NonSubmodular::kReject;
  for (int trial = 0; trial < 40; ++trial) {
    const int k = 4 + trial % 3;
    const double h = step(rng);
    const double cap = h * (2.0 + trial % 2) + 0.5 * h * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    FactorGraph g = testing::random_potts(6, k, {}, 1.5, 0.0, rng);
    double v_min = std::numeric_limits<double>::infinity(), v_max = 0.0;
    for (const auto& [i, j] : testing::grid_edges(2, 3)) {
      const double wij = w(rng);
      Eigen::MatrixXd t(k, k);
      for (int a = 0; a < k; ++a) {
        for (int b = 0; b < k; ++b) {
          const double v = wij * std::min(std::abs(a * h - b * h), cap);
          t(a, b) = -v;
          if (a != b) {
            v_min = std::min(v_min, v);
            v_max = std::max(v_max, v);
          }
        }
      }
      g.add_pairwise(i, j, t);
    }
    const auto exact = testing::enumerate(g);
    GraphCutResult r;
    ASSERT_NO_THROW(r = AlphaExpansion(strict).run(g)) << "trial " << trial;
    EXPECT_EQ(r.truncated_terms, 0);
    // Boykov et al. 2001, Theorem 6.1 with c = max V / min V.
    const auto [eu, ep] = testing::unary_and_pairwise_energy(g, exact.argmin);
    EXPECT_LE(r.energy, eu + 2.0 * (v_max / v_min) * ep + 1e-9) << "trial " << trial;
  }
}

TEST(AlphaExpansion, AvoidsZeroPotentials) {
  FactorGraph g;
  g.add_variables(3, 3);
  Eigen::ArrayXd u(3);
  u << -std::numeric_limits<double>::infinity(), 0.0, 0.0;
  g.add_unary(0, -Eigen::ArrayXd::LinSpaced(3, 2.0, 0.0));  // prefers label 2
  g.add_unary(1, u);
  Eigen::MatrixXd potts = Eigen::MatrixXd::Constant(3, 3, -1.0);
  potts.diagonal().setZero();
  g.add_pairwise(0, 1, potts);
  g.add_pairwise(1, 2, potts);
  const auto exact = testing::enumerate(g);
  const GraphCutResult r = AlphaExpansion().run(g);
  EXPECT_TRUE(std::isfinite(r.energy));
  EXPECT_NE(r.assignment[1], 0);
  const auto [eu, ep] = testing::unary_and_pairwise_energy(g, exact.argmin);
  EXPECT_LE(r.energy, eu + 2.0 * ep + 1e-9);
}

TEST(AlphaExpansion, ValidatesItsOptions) {
  AlphaExpansion::Options o;
  o.max_sweeps = 0;
  EXPECT_THROW(AlphaExpansion{o}, OptionsError);
}

TEST(AlphaExpansion, StopsWhenTheCallbackSaysSo) {
  std::mt19937 rng(31);
  const FactorGraph g = testing::random_potts(9, 4, testing::grid_edges(3, 3), 1.0, 3.0, rng);
  AlphaExpansion::Options o;
  int calls = 0;
  o.callback = [&](const IterationInfo&) { return ++calls < 1; };
  const GraphCutResult r = AlphaExpansion(o).run(g);
  EXPECT_LE(r.iterations, 1);
  EXPECT_LE(calls, 1);
}

}  // namespace
}  // namespace pgm
