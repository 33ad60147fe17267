#include "pgm/icm.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "pgm/greedy_icm.hpp"
#include "pgm/pairwise_model.hpp"
#include "test_models.hpp"

namespace pgm {
namespace {

// Two binary variables: the unaries prefer (0, 0) a little, the pairwise term
// rewards (1, 1) a lot. (0, 0) is a local optimum (energy -0.2) that single
// flips cannot leave; (1, 1) is the MAP (energy -5).
FactorGraph trap() {
  FactorGraph g;
  g.add_variables(2, 2);
  Eigen::ArrayXd u(2);
  u << 0.1, 0.0;
  g.add_unary(0, u);
  g.add_unary(1, u);
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(2, 2);
  p(1, 1) = 5.0;
  g.add_pairwise(0, 1, p);
  return g;
}

TEST(Icm, StopsWhenASweepChangesNothing) {
  test::ModelSpec s;
  s.labels = 3;
  s.seed = 5;
  const FactorGraph g = test::grid(4, 4, s);
  std::vector<IterationInfo> seen;
  Icm::Options o;
  o.callback = [&](const IterationInfo& i) {
    seen.push_back(i);
    return true;
  };
  const MapResult r = Icm(o).solve(g);
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, static_cast<int>(seen.size()));
  EXPECT_EQ(seen.back().change, 0.0);
  for (std::size_t k = 0; k + 1 < seen.size(); ++k) EXPECT_GT(seen[k].change, 0.0) << "sweep " << k + 1;
  EXPECT_NEAR(seen.back().energy, g.energy(r.assignment), 1e-12);
  EXPECT_NEAR(r.energy, g.energy(r.assignment), 1e-12);
}

TEST(Icm, StaysInALocalOptimumThatSingleFlipsCannotLeave) {
  const MapResult r = Icm().solve(trap());
  EXPECT_EQ(r.assignment, (Assignment{0, 0}));
  EXPECT_NEAR(r.energy, -0.2, 1e-12);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);
}

// Beyond the sizes whose work buffers live on the stack (more than 64
// variables and labels): still a single-flip local optimum.
TEST(Icm, LargeModelsEndInASingleFlipLocalOptimum) {
  for (const int labels : {3, 70}) {
    test::ModelSpec s;
    s.labels = labels;
    s.seed = 9;
    const FactorGraph g = test::grid(12, 12, s);
    const MapResult r = Icm().solve(g);
    ASSERT_TRUE(r.converged);
    EXPECT_NEAR(r.energy, g.energy(r.assignment), 1e-9);
    Assignment x = r.assignment;
    for (int v = 0; v < g.num_variables(); ++v) {
      const int keep = x[static_cast<std::size_t>(v)];
      for (int l = 0; l < g.cardinality(v); ++l) {
        x[static_cast<std::size_t>(v)] = l;
        EXPECT_GE(g.energy(x), r.energy - 1e-9) << "variable " << v << " label " << l;
      }
      x[static_cast<std::size_t>(v)] = keep;
    }
  }
}

TEST(Icm, RandomRestartsKeepTheLowestEnergyRun) {
  Icm::Options o;
  o.restarts = 6;
  o.seed = 3;
  const MapResult r = Icm(o).solve(trap());
  // A random start at (1, 1) or (1, 0) / (0, 1) reaches the MAP; six restarts
  // with this seed include one.
  EXPECT_NEAR(r.energy, -5.0, 1e-12);
  EXPECT_EQ(r.assignment, (Assignment{1, 1}));
}

TEST(Icm, NeverEndsWorseThanAGivenStart) {
  test::ModelSpec s;
  s.labels = 4;
  s.seed = 11;
  const FactorGraph g = test::complete(6, s);
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    Icm::Options o;
    o.start = IcmStart::kGiven;
    o.order = trial % 2 ? IcmOrder::kRandom : IcmOrder::kIndex;
    for (int v = 0; v < g.num_variables(); ++v) o.initial.push_back(std::uniform_int_distribution<int>(0, 3)(rng));
    const MapResult r = Icm(o).solve(g);
    EXPECT_LE(r.energy, g.energy(o.initial) + 1e-12);
  }
}

TEST(Icm, EqualSeedsGiveEqualRuns) {
  test::ModelSpec s;
  s.labels = 3;
  s.seed = 9;
  const FactorGraph g = test::grid(5, 5, s);
  Icm::Options o;
  o.order = IcmOrder::kRandom;
  o.start = IcmStart::kRandom;
  o.restarts = 2;
  o.seed = 42;
  const MapResult a = Icm(o).solve(g);
  const MapResult b = Icm(o).solve(g);
  EXPECT_EQ(a.assignment, b.assignment);
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST(Icm, PairwiseModelAndFactorGraphEntryPointsAgree) {
  test::ModelSpec s;
  s.labels = 5;
  s.seed = 4;
  const FactorGraph g = test::grid(4, 5, s);
  const MapResult a = Icm().solve(g);
  const MapResult b = Icm().solve(PairwiseModel::from(g));
  EXPECT_EQ(a.assignment, b.assignment);
  EXPECT_NEAR(a.energy, b.energy, 1e-12);
}

TEST(Icm, HigherOrderGraphsEndInALocalOptimum) {
  test::ModelSpec s;
  s.labels = 3;
  s.seed = 8;
  const FactorGraph g = test::higher_order(8, false, s);
  const MapResult r = Icm().solve(g);
  ASSERT_TRUE(r.converged);
  for (int v = 0; v < g.num_variables(); ++v) {
    Assignment y = r.assignment;
    for (int l = 0; l < 3; ++l) {
      y[static_cast<std::size_t>(v)] = l;
      EXPECT_GE(g.energy(y), r.energy - 1e-12);
    }
  }
}

TEST(Icm, CallbackFalseStopsTheRun) {
  test::ModelSpec s;
  s.labels = 4;
  s.seed = 12;
  const FactorGraph g = test::grid(6, 6, s);
  Icm::Options o;
  o.start = IcmStart::kRandom;
  o.restarts = 3;
  int calls = 0;
  o.callback = [&](const IterationInfo&) { return ++calls < 1; };
  const MapResult r = Icm(o).solve(g);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_FALSE(r.converged);
}

TEST(Icm, OptionsValidationNamesTheField) {
  auto message = [](Icm::Options o) {
    try {
      Icm{o};
    } catch (const OptionsError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Icm::Options o;
  o.max_sweeps = 0;
  EXPECT_NE(message(o).find("max_sweeps"), std::string::npos);
  o = {};
  o.restarts = -1;
  EXPECT_NE(message(o).find("restarts"), std::string::npos);
  o = {};
  o.start = IcmStart::kGiven;
  EXPECT_NE(message(o).find("initial"), std::string::npos);
  o.initial = {0};
  EXPECT_THROW(Icm(o).solve(trap()), ModelError);
  o.initial = {0, 2};
  EXPECT_THROW(Icm(o).solve(trap()), ModelError);
  EXPECT_THROW(parse_icm_order("backwards"), OptionsError);
  EXPECT_EQ(parse_icm_start(to_string(IcmStart::kRandom)), IcmStart::kRandom);
}

TEST(Icm, ImpossibleStartsAreLeftWhenAFlipMakesThemPossible) {
  FactorGraph g;
  g.add_variables(2, 2);
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(2, 2);
  p(0, 0) = -std::numeric_limits<double>::infinity();
  g.add_pairwise(0, 1, p);
  Icm::Options o;
  o.start = IcmStart::kGiven;
  o.initial = {0, 0};
  const MapResult r = Icm(o).solve(g);
  EXPECT_TRUE(std::isfinite(r.energy));
  EXPECT_EQ(r.assignment, (Assignment{1, 0}));
}

TEST(GreedyIcm, TakesTheLargestDecreaseFirst) {
  FactorGraph g;
  g.add_variables(3, 2);
  const double gains[3] = {1.0, 3.0, 2.0};
  for (int v = 0; v < 3; ++v) {
    Eigen::ArrayXd u(2);
    u << 0.0, gains[v];
    g.add_unary(v, u);
  }
  GreedyIcm::Options o;
  o.start = IcmStart::kGiven;
  o.initial = {0, 0, 0};
  std::vector<double> decreases;
  o.callback = [&](const IterationInfo& i) {
    decreases.push_back(i.change);
    return true;
  };
  const MapResult r = GreedyIcm(o).solve(g);
  EXPECT_EQ(decreases, (std::vector<double>{3.0, 2.0, 1.0}));
  EXPECT_EQ(r.assignment, (Assignment{1, 1, 1}));
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 3);
}

TEST(GreedyIcm, EndsInASingleFlipLocalOptimumNoWorseThanItsStart) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    test::ModelSpec s;
    s.labels = 3;
    s.seed = seed;
    const FactorGraph g = seed % 2 ? test::grid(4, 4, s) : test::higher_order(7, false, s);
    GreedyIcm::Options o;
    o.start = IcmStart::kRandom;
    o.seed = seed;
    const MapResult r = GreedyIcm(o).solve(g);
    std::mt19937_64 rng(seed);
    Assignment start;
    for (int v = 0; v < g.num_variables(); ++v) start.push_back(std::uniform_int_distribution<int>(0, 2)(rng));
    EXPECT_LE(r.energy, g.energy(start) + 1e-12);
    EXPECT_TRUE(r.converged);
    for (int v = 0; v < g.num_variables(); ++v) {
      Assignment y = r.assignment;
      for (int l = 0; l < 3; ++l) {
        y[static_cast<std::size_t>(v)] = l;
        EXPECT_GE(g.energy(y), r.energy - 1e-12);
      }
    }
  }
}

TEST(GreedyIcm, MaxStepsCutsTheRunShort) {
  FactorGraph g;
  g.add_variables(3, 2);
  Eigen::ArrayXd u(2);
  u << 0.0, 1.0;
  for (int v = 0; v < 3; ++v) g.add_unary(v, u);
  GreedyIcm::Options o;
  o.start = IcmStart::kGiven;
  o.initial = {0, 0, 0};
  o.max_steps = 2;
  const MapResult r = GreedyIcm(o).solve(g);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_FALSE(r.converged);
  EXPECT_NEAR(r.energy, -2.0, 1e-12);
  o.max_steps = 0;
  EXPECT_THROW(GreedyIcm{o}, OptionsError);
}

}  // namespace
}  // namespace pgm
