#include "pgm/loopy_bp.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pgm/fg_format.hpp"
#include "pgm/methods.hpp"
#include "test_models.hpp"

namespace pgm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double max_belief_difference(const MarginalResult& a, const MarginalResult& b) {
  double d = 0.0;
  for (std::size_t v = 0; v < a.variable_beliefs.size(); ++v) {
    d = std::max(d, (a.variable_beliefs[v] - b.variable_beliefs[v]).abs().maxCoeff());
  }
  return d;
}

bool has_nan(const MarginalResult& r) {
  for (const auto& b : r.variable_beliefs) {
    if (b.isNaN().any()) return true;
  }
  for (const auto& b : r.factor_beliefs) {
    if (b.isNaN().any()) return true;
  }
  return r.log_z && std::isnan(*r.log_z);
}

LoopyBp bp(BpSchedule s, bool fast = true, double damping = 0.0) {
  LoopyBp::Options o;
  o.schedule = s;
  o.pairwise_fast_path = fast;
  o.damping = damping;
  return LoopyBp(o);
}

TEST(LoopyBp, HandComputedTwoVariableModel) {
  // p(a, b) proportional to exp(u(a) + w [a == b]).
  FactorGraph g;
  g.add_variables(2, 2);
  Eigen::ArrayXd u(2);
  u << 0.0, 1.0;
  g.add_unary(0, u);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(2, 2);
  w(0, 0) = w(1, 1) = 2.0;
  g.add_pairwise(0, 1, w);
  const double z = std::exp(2.0) + 1.0 + std::exp(1.0) + std::exp(3.0);
  for (bool fast : {true, false}) {
    const MarginalResult r = bp(BpSchedule::kSequential, fast).solve_marginals(g);
    ASSERT_TRUE(r.log_z.has_value());
    EXPECT_NEAR(*r.log_z, std::log(z), 1e-12);
    EXPECT_NEAR(r.variable_beliefs[0][1], (std::exp(1.0) + std::exp(3.0)) / z, 1e-12);
    EXPECT_NEAR(r.variable_beliefs[1][1], (1.0 + std::exp(3.0)) / z, 1e-12);
    EXPECT_NEAR(r.factor_beliefs[1][1], std::exp(1.0) / z, 1e-12);  // (a=1, b=0)
    EXPECT_TRUE(r.converged);
  }
}

TEST(LoopyBp, SchedulesAgreeOnTrees) {
  test::ModelSpec s;
  s.labels = 3;
  s.seed = 21;
  const FactorGraph g = test::random_tree(10, s);
  const test::Exact ex = test::enumerate(g);
  for (bool fast : {true, false}) {
    const MarginalResult p = bp(BpSchedule::kParallel, fast).solve_marginals(g);
    const MarginalResult q = bp(BpSchedule::kSequential, fast).solve_marginals(g);
    const MarginalResult r = bp(BpSchedule::kResidual, fast).solve_marginals(g);
    for (const auto* x : {&p, &q, &r}) {
      EXPECT_TRUE(x->converged);
      EXPECT_NEAR(*x->log_z, ex.log_z, 1e-9);
    }
    EXPECT_LT(max_belief_difference(p, q), 1e-9);
    EXPECT_LT(max_belief_difference(p, r), 1e-9);
    // Sequential in index order needs no more iterations than flooding.
    EXPECT_LE(q.iterations, p.iterations);
  }
}

TEST(LoopyBp, FastPathAndLogDomainReachTheSameFixedPointOnLoops) {
  test::ModelSpec s;
  s.labels = 3;
  s.scale = 0.5;
  s.seed = 3;
  const FactorGraph g = test::grid(4, 4, s);
  for (BpSchedule sch : {BpSchedule::kParallel, BpSchedule::kSequential, BpSchedule::kResidual}) {
    const MarginalResult a = bp(sch, true).solve_marginals(g);
    const MarginalResult b = bp(sch, false).solve_marginals(g);
    ASSERT_TRUE(a.converged);
    ASSERT_TRUE(b.converged);
    EXPECT_LT(max_belief_difference(a, b), 1e-8);
    EXPECT_NEAR(*a.log_z, *b.log_z, 1e-8);
  }
}

TEST(LoopyBp, DampingKeepsTheFixedPoint) {
  test::ModelSpec s;
  s.labels = 2;
  s.scale = 0.5;
  s.seed = 13;
  const FactorGraph g = test::grid(3, 4, s);
  for (bool fast : {true, false}) {
    const MarginalResult a = bp(BpSchedule::kParallel, fast).solve_marginals(g);
    const MarginalResult b = bp(BpSchedule::kParallel, fast, 0.5).solve_marginals(g);
    const MarginalResult c = bp(BpSchedule::kResidual, fast, 0.5).solve_marginals(g);
    ASSERT_TRUE(a.converged && b.converged && c.converged);
    EXPECT_LT(max_belief_difference(a, b), 1e-7);
    EXPECT_LT(max_belief_difference(a, c), 1e-7);
    EXPECT_GT(b.iterations, a.iterations);  // damping slows the approach
  }
}

TEST(LoopyBp, NonConvergenceIsReportedHonestly) {
  // A frustrated triangle: strong repulsive couplings and unequal fields.
  FactorGraph g;
  g.add_variables(3, 2);
  const double field[3] = {0.3, -0.2, 0.1};
  for (int v = 0; v < 3; ++v) {
    Eigen::ArrayXd u(2);
    u << field[v], -field[v];
    g.add_unary(v, u);
  }
  Eigen::MatrixXd rep(2, 2);
  rep << -3.0, 3.0, 3.0, -3.0;
  g.add_pairwise(0, 1, rep);
  g.add_pairwise(1, 2, rep);
  g.add_pairwise(2, 0, rep);
  for (bool fast : {true, false}) {
    for (BpSchedule sch : {BpSchedule::kParallel, BpSchedule::kSequential, BpSchedule::kResidual}) {
      LoopyBp::Options o;
      o.schedule = sch;
      o.pairwise_fast_path = fast;
      o.max_iterations = 3;
      o.tolerance = 1e-12;
      const MarginalResult r = LoopyBp(o).solve_marginals(g);
      EXPECT_FALSE(r.converged);
      EXPECT_EQ(r.iterations, 3);
      EXPECT_GT(r.last_change, o.tolerance);
      EXPECT_FALSE(has_nan(r));
      const MapResult m = LoopyBp(o).solve_map(g);
      EXPECT_FALSE(m.converged);
      EXPECT_NEAR(m.energy, g.energy(m.assignment), 1e-12);
    }
  }
}

TEST(LoopyBp, CallbackFalseStops) {
  test::ModelSpec s;
  s.seed = 2;
  const FactorGraph g = test::grid(5, 5, s);
  LoopyBp::Options o;
  o.tolerance = 0.0;
  std::vector<int> seen;
  o.callback = [&](const IterationInfo& i) {
    seen.push_back(i.iteration);
    EXPECT_TRUE(std::isnan(i.energy));
    EXPECT_GE(i.change, 0.0);
    return i.iteration < 2;
  };
  const MarginalResult r = LoopyBp(o).solve_marginals(g);
  EXPECT_EQ(seen, (std::vector<int>{1, 2}));
  EXPECT_EQ(r.iterations, 2);
  EXPECT_FALSE(r.converged);
}

TEST(LoopyBp, OptionsValidationNamesTheField) {
  auto message = [](LoopyBp::Options o) {
    try {
      LoopyBp{o};
    } catch (const OptionsError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  LoopyBp::Options o;
  o.damping = 1.0;
  EXPECT_NE(message(o).find("damping"), std::string::npos);
  o.damping = -0.1;
  EXPECT_NE(message(o).find("damping"), std::string::npos);
  o = {};
  o.tolerance = std::nan("");
  EXPECT_NE(message(o).find("tolerance"), std::string::npos);
  o = {};
  o.max_iterations = 0;
  EXPECT_NE(message(o).find("max_iterations"), std::string::npos);
  EXPECT_THROW(parse_bp_schedule("flooding"), OptionsError);
  EXPECT_EQ(parse_bp_schedule(to_string(BpSchedule::kResidual)), BpSchedule::kResidual);
  EXPECT_EQ(parse_bp_semiring("max"), BpSemiring::kMaxProduct);
}

TEST(LoopyBp, RegistryRejectsUnknownAndBadParameters) {
  try {
    make_marginal_solver(Method::kLoopyBp, {{"dampign", "0.5"}, {"schedule", "residual"}});
    FAIL() << "no exception";
  } catch (const OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("dampign"), std::string::npos);
  }
  EXPECT_THROW(make_marginal_solver(Method::kLoopyBp, {{"damping", "lots"}}), OptionsError);
  EXPECT_THROW(make_marginal_solver(Method::kLoopyBp, {{"damping", "1.5"}}), OptionsError);
  EXPECT_THROW(make_marginal_solver(Method::kLoopyBp, {{"max_iter", "1e3"}}), OptionsError);
  EXPECT_THROW(make_marginal_solver(Method::kIcm), OptionsError);
  EXPECT_THROW(parse_method("belief-propagation"), OptionsError);
  EXPECT_EQ(parse_method("lbp"), Method::kLoopyBp);
  EXPECT_NO_THROW(make_map_solver(
      Method::kLoopyBp, {{"schedule", "residual"}, {"damping", "0.3"}, {"tol", "1e-9"}, {"max_iter", "500"}}));
  EXPECT_NO_THROW(make_map_solver(Method::kIcm, {{"seed", "1"}, {"restarts", "4"}, {"order", "random"}}));
}

TEST(LoopyBp, HardZerosNeverGiveNaN) {
  test::ModelSpec s;
  s.labels = 3;
  s.hard_zero_fraction = 0.5;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    s.seed = seed;
    const FactorGraph g = test::grid(3, 3, s);
    for (bool fast : {true, false}) {
      for (BpSchedule sch : {BpSchedule::kParallel, BpSchedule::kSequential, BpSchedule::kResidual}) {
        LoopyBp::Options o;
        o.schedule = sch;
        o.pairwise_fast_path = fast;
        o.max_iterations = 50;
        const MarginalResult r = LoopyBp(o).solve_marginals(g);
        EXPECT_FALSE(has_nan(r));
        EXPECT_FALSE(std::isnan(r.last_change));
        const MapResult m = LoopyBp(o).solve_map(g);
        EXPECT_FALSE(std::isnan(m.energy));
      }
    }
  }
}

TEST(LoopyBp, ContradictionsGiveMinusInfinityLogZ) {
  // x0 must be 0, x1 must be 0, and (0, 0) is forbidden: Z = 0.
  FactorGraph g;
  g.add_variables(2, 2);
  Eigen::ArrayXd only0(2);
  only0 << 0.0, -kInf;
  g.add_unary(0, only0);
  g.add_unary(1, only0);
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(2, 2);
  p(0, 0) = -kInf;
  g.add_pairwise(0, 1, p);
  for (bool fast : {true, false}) {
    for (BpSchedule sch : {BpSchedule::kParallel, BpSchedule::kSequential, BpSchedule::kResidual}) {
      const MarginalResult r = bp(sch, fast).solve_marginals(g);
      ASSERT_TRUE(r.log_z.has_value());
      EXPECT_EQ(*r.log_z, -kInf);
      EXPECT_FALSE(has_nan(r));
      const MapResult m = bp(sch, fast).solve_map(g);
      EXPECT_EQ(m.energy, kInf);
    }
  }
}

TEST(LoopyBp, MaxProductBreaksTiesConsistently) {
  // Attractive Potts chain without fields: every constant labelling is a MAP
  // and all max-marginals tie; the decoded labels must still agree.
  FactorGraph g;
  const int n = 7;
  const int k = 3;
  g.add_variables(n, k);
  Eigen::MatrixXd potts = Eigen::MatrixXd::Identity(k, k);
  for (int v = 0; v + 1 < n; ++v) g.add_pairwise(v, v + 1, potts);
  g.add_pairwise(6, 3, potts);  // closes the loop 3-4-5-6
  for (bool fast : {true, false}) {
    const MapResult r = bp(BpSchedule::kSequential, fast).solve_map(g);
    EXPECT_NEAR(r.energy, -static_cast<double>(n), 1e-12);
  }
  FactorGraph tree;
  tree.add_variables(n, k);
  for (int v = 1; v < n; ++v) tree.add_pairwise((v - 1) / 2, v, potts);
  for (bool fast : {true, false}) {
    const MapResult r = bp(BpSchedule::kParallel, fast).solve_map(tree);
    EXPECT_NEAR(r.energy, -static_cast<double>(n - 1), 1e-12);
    EXPECT_TRUE(r.converged);
  }
}

// Loopy constraint models: every pairwise entry a zero with probability
// 0.45, and one variable observed. Many labels tie in the max-marginals.
struct ObservedModel {
  FactorGraph graph;  // with the evidence clamped
  int observed;       // the label of the last variable
};

ObservedModel constrained_model(int seed) {
  std::mt19937 rng(static_cast<std::mt19937::result_type>(seed));
  const int kind = seed % 3;
  const int n = kind == 0 ? 9 : kind == 1 ? 6 : 8;
  const int k = 3;
  std::vector<std::pair<int, int>> edges;
  if (kind == 0) {
    for (int v = 0; v < 9; ++v) {
      if (v % 3 < 2) edges.emplace_back(v, v + 1);
      if (v < 6) edges.emplace_back(v, v + 3);
    }
  } else if (kind == 1) {
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) edges.emplace_back(i, j);
    }
  } else {
    for (int v = 0; v + 1 < n; ++v) edges.emplace_back(v, v + 1);
    edges.emplace_back(0, n - 1);
  }
  FactorGraph g;
  g.add_variables(n, k);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& [i, j] : edges) {
    Eigen::MatrixXd t(k, k);
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b < k; ++b) t(a, b) = u(rng) < 0.45 ? -std::numeric_limits<double>::infinity() : 0.0;
    }
    g.add_pairwise(i, j, t);
  }
  const int observed = static_cast<int>(rng() % k);
  return {g.clamped({{n - 1, observed}}), observed};
}

TEST(LoopyBp, MapDecodingRespectsEvidenceAndZeros) {
  int feasible = 0;
  for (int seed = 1; seed <= 200; ++seed) {
    const auto [g, observed] = constrained_model(seed);
    const test::Exact ex = test::enumerate(g);
    if (!std::isfinite(ex.min_energy)) continue;
    ++feasible;
    for (bool fast : {true, false}) {
      LoopyBp::Options o;
      o.pairwise_fast_path = fast;
      const MapResult r = LoopyBp(o).solve_map(g);
      EXPECT_TRUE(std::isfinite(test::score_of(g, r.assignment)))
          << "seed " << seed << (fast ? " (fast path)" : " (log domain)")
          << ": a labelling of probability zero although one of energy " << ex.min_energy << " exists";
      EXPECT_EQ(r.assignment[static_cast<std::size_t>(g.num_variables() - 1)], observed)
          << "seed " << seed << ": the evidence is not kept";
    }
  }
  EXPECT_GT(feasible, 50);
}

TEST(LoopyBp, MapDecodingRespectsZerosOfHigherOrderFactors) {
  // Triples of a loop whose tables forbid many configurations; the decoding
  // runs on the log-domain engine.
  int feasible = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    test::ModelSpec spec;
    spec.labels = 3;
    spec.hard_zero_fraction = 0.6;
    spec.seed = seed;
    const FactorGraph g = test::higher_order(7, false, spec).clamped({{3, static_cast<int>(seed % 3)}});
    const test::Exact ex = test::enumerate(g);
    if (!std::isfinite(ex.min_energy)) continue;
    ++feasible;
    const MapResult r = LoopyBp().solve_map(g);
    EXPECT_TRUE(std::isfinite(test::score_of(g, r.assignment))) << "seed " << seed;
    EXPECT_EQ(r.assignment[3], static_cast<int>(seed % 3));
  }
  EXPECT_GT(feasible, 10);
}

TEST(LoopyBp, SumProductBeliefsCanBeDecodedToo) {
  test::ModelSpec s;
  s.labels = 3;
  s.seed = 17;
  const FactorGraph g = test::chain(6, s);
  LoopyBp::Options o;
  o.semiring = BpSemiring::kSumProduct;
  const MapResult r = LoopyBp(o).solve_map(g);
  EXPECT_NEAR(r.energy, g.energy(r.assignment), 1e-12);
  o.semiring = BpSemiring::kMaxProduct;
  const MarginalResult mm = LoopyBp(o).solve_marginals(g);
  EXPECT_FALSE(mm.log_z.has_value());
  // Max-marginals: the largest entry of every variable belongs to the MAP.
  const test::Exact ex = test::enumerate(g);
  ASSERT_EQ(ex.minimisers.size(), 1u);
  for (int v = 0; v < g.num_variables(); ++v) {
    Eigen::Index best = 0;
    mm.variable_beliefs[static_cast<std::size_t>(v)].maxCoeff(&best);
    EXPECT_EQ(best, ex.minimisers[0][static_cast<std::size_t>(v)]);
  }
}

// libDAI's own reference run on its test graph: a 4x4 binary Ising grid.
TEST(LoopyBp, MatchesLibDaiOnTestfast) {
  const std::filesystem::path path = std::filesystem::path(CA_SHARED_DIR) / "data/pgm-reference/testfast.fg";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "reference model not found: " << path;
  const FactorGraph g = read_fg(path).graph;
  const test::Exact ex = test::enumerate(g);
  for (bool fast : {true, false}) {
    for (BpSchedule sch : {BpSchedule::kParallel, BpSchedule::kSequential, BpSchedule::kResidual}) {
      SCOPED_TRACE(to_string(sch) + (fast ? " fast" : " log-domain"));
      const MarginalResult r = bp(sch, fast).solve_marginals(g);
      ASSERT_TRUE(r.converged);
      double max_err = 0.0;
      double sum_err = 0.0;
      for (int v = 0; v < g.num_variables(); ++v) {
        const double tv =
            0.5 *
            (r.variable_beliefs[static_cast<std::size_t>(v)] - ex.marginals[static_cast<std::size_t>(v)]).abs().sum();
        max_err = std::max(max_err, tv);
        sum_err += tv;
      }
      double max_fac = 0.0;
      for (std::size_t f = 0; f < ex.factor_marginals.size(); ++f) {
        max_fac = std::max(max_fac, 0.5 * (r.factor_beliefs[f] - ex.factor_marginals[f]).abs().sum());
      }
      // libDAI (testfast.out, every BP schedule): 8.924e-03, 3.480e-03, 5.619e-02, +7.187e-04.
      EXPECT_NEAR(max_err, 8.924e-03, 5e-7);
      EXPECT_NEAR(sum_err / g.num_variables(), 3.480e-03, 5e-7);
      EXPECT_NEAR(max_fac, 5.619e-02, 5e-6);
      EXPECT_NEAR(*r.log_z - ex.log_z, 7.187e-04, 5e-8);
    }
  }
}

}  // namespace
}  // namespace pgm
