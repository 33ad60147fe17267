#include "pgm/run_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pgm/errors.hpp"
#include "pgm/methods.hpp"
#include "test_models.hpp"

namespace pgm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------
// The monitor on a fake clock: time passes only when a test says so.

double fake_now = 0.0;
double fake_clock() { return fake_now; }

IterationInfo info(int iteration, double change = 0.5) { return IterationInfo{iteration, change, kNaN}; }

// A run that stopped after `iterations` iterations for `reason`, without
// converging.
void expect_stopped(const RunStats& s, int iterations, StopReason reason) {
  EXPECT_EQ(s.iterations, iterations);
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.stop_reason, reason);
}

TEST(Stopwatch, MeasuresFromItsStartOrLastRestart) {
  fake_now = 10.0;
  Stopwatch w(&fake_clock);
  EXPECT_EQ(w.seconds(), 0.0);
  fake_now = 12.5;
  EXPECT_EQ(w.seconds(), 2.5);
  w.restart();
  EXPECT_EQ(w.seconds(), 0.0);
  fake_now = 13.0;
  EXPECT_EQ(w.seconds(), 0.5);
}

TEST(Stopwatch, OfTheSteadyClockNeverRunsBackwards) {
  const Stopwatch w;
  const double a = w.seconds();
  const double b = w.seconds();
  EXPECT_GE(a, 0.0);
  EXPECT_GE(b, a);
}

TEST(RunMonitor, WithoutCallbackOrLimitRunsUntilTheSolverStops) {
  fake_now = 0.0;
  const IterationCallback none;
  RunMonitor m(none, 0.0, &fake_clock);
  for (int it = 1; it <= 5; ++it) {
    fake_now += 1000.0;
    EXPECT_TRUE(m.iteration(info(it, 1.0 / it)));
  }
  EXPECT_FALSE(m.interrupted());
  RunStats s;
  fake_now += 1.0;
  m.finish(s, StopReason::kIterationLimit);
  EXPECT_EQ(s.iterations, 5);
  EXPECT_EQ(s.last_change, 0.2);
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.stop_reason, StopReason::kIterationLimit);
  EXPECT_EQ(s.seconds, 5001.0);
}

TEST(RunMonitor, TheLastIterationEndsTheRunWithTheSolversReason) {
  fake_now = 0.0;
  const IterationCallback none;
  RunMonitor m(none, 0.0, &fake_clock);
  EXPECT_TRUE(m.iteration(info(1)));
  EXPECT_FALSE(m.iteration(info(2, 0.0), true));
  EXPECT_FALSE(m.interrupted());
  RunStats s;
  m.finish(s, StopReason::kConverged);
  EXPECT_EQ(s.iterations, 2);
  EXPECT_EQ(s.last_change, 0.0);
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(s.stop_reason, StopReason::kConverged);
}

TEST(RunMonitor, ACallbackThatSaysStopEndsTheRunNotConverged) {
  fake_now = 0.0;
  std::vector<int> seen;
  const IterationCallback cb = [&](const IterationInfo& i) {
    seen.push_back(i.iteration);
    return i.iteration < 3;
  };
  RunMonitor m(cb, 0.0, &fake_clock);
  EXPECT_TRUE(m.iteration(info(1)));
  EXPECT_TRUE(m.iteration(info(2)));
  // Iteration 3 would have ended the run converged: the callback still wins.
  EXPECT_FALSE(m.iteration(info(3, 0.0), true));
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(m.interrupted());
  RunStats s;
  m.finish(s, StopReason::kConverged);
  expect_stopped(s, 3, StopReason::kCallback);
}

TEST(RunMonitor, TheTimeLimitEndsTheFirstIterationThatEndsPastIt) {
  fake_now = 100.0;
  int calls = 0;
  const IterationCallback cb = [&](const IterationInfo&) { return ++calls > 0; };
  RunMonitor m(cb, 2.5, &fake_clock);
  fake_now = 101.0;
  EXPECT_TRUE(m.iteration(info(1)));
  fake_now = 102.0;
  EXPECT_TRUE(m.iteration(info(2)));
  fake_now = 102.5;  // exactly at the limit: stop
  EXPECT_FALSE(m.iteration(info(3)));
  EXPECT_EQ(calls, 3);  // the callback saw the iteration the limit ended
  RunStats s;
  m.finish(s, StopReason::kIterationLimit);
  expect_stopped(s, 3, StopReason::kTimeLimit);
  EXPECT_EQ(s.seconds, 2.5);
}

TEST(RunMonitor, ARunThatEndsAnywayIsNotCutByTheTimeLimit) {
  fake_now = 0.0;
  const IterationCallback none;
  RunMonitor m(none, 1.0, &fake_clock);
  fake_now = 5.0;
  EXPECT_FALSE(m.iteration(info(1, 0.0), true));
  EXPECT_FALSE(m.interrupted());
  RunStats s;
  m.finish(s, StopReason::kConverged);
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(s.stop_reason, StopReason::kConverged);
}

TEST(RunMonitor, ZeroAndInfinityMeanNoTimeLimit) {
  for (double limit : {0.0, kInf}) {
    fake_now = 0.0;
    const IterationCallback none;
    RunMonitor m(none, limit, &fake_clock);
    for (int it = 1; it <= 3; ++it) {
      fake_now += 1e300;
      EXPECT_TRUE(m.iteration(info(it))) << "limit " << limit;
    }
  }
}

TEST(RunMonitor, WithNoIterationReportsZeroIterations) {
  fake_now = 0.0;
  const IterationCallback none;
  const RunMonitor m(none, 0.0, &fake_clock);
  RunStats s;
  s.iterations = 7;
  s.last_change = 3.0;
  m.finish(s, StopReason::kConverged);
  EXPECT_EQ(s.iterations, 0);
  EXPECT_EQ(s.last_change, 0.0);
  EXPECT_TRUE(s.converged);
}

TEST(RunMonitor, ASinglePassFillsItsOwnReason) {
  fake_now = 1.0;
  const Stopwatch w(&fake_clock);
  fake_now = 1.25;
  RunStats exact, truncated;
  finish_single_pass(exact, w, StopReason::kExact);
  finish_single_pass(truncated, w, StopReason::kSinglePass);
  EXPECT_EQ(exact.iterations, 1);
  EXPECT_TRUE(exact.converged);
  EXPECT_EQ(exact.seconds, 0.25);
  EXPECT_FALSE(truncated.converged);
  EXPECT_EQ(truncated.stop_reason, StopReason::kSinglePass);
}

TEST(StopReason, NamesRoundTripAndOnlyFinishedRunsCountAsConverged) {
  const std::vector<std::string_view> names = stop_reason_names();
  ASSERT_EQ(names.size(), 10u);
  EXPECT_EQ(names[0], "none");
  EXPECT_EQ(to_string(StopReason::kTimeLimit), "time-limit");
  EXPECT_EQ(to_string(StopReason::kIterationLimit), "iteration-limit");
  std::vector<std::string_view> converging;
  for (std::string_view n : names) {
    const StopReason r = parse_stop_reason(n);
    EXPECT_EQ(to_string(r), n);
    if (is_converged(r)) converging.push_back(n);
  }
  EXPECT_EQ(converging, (std::vector<std::string_view>{"converged", "exact"}));
  try {
    parse_stop_reason("done");
    ADD_FAILURE() << "an unknown name parsed";
  } catch (const OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown stop reason 'done' (expected none, converged,"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(RunStats{}.stop_reason, StopReason::kNone);
}

TEST(ValidateMaxSeconds, RejectsNegativeAndNaN) {
  EXPECT_NO_THROW(validate_max_seconds(0.0));
  EXPECT_NO_THROW(validate_max_seconds(0.5));
  EXPECT_NO_THROW(validate_max_seconds(kInf));
  EXPECT_THROW(validate_max_seconds(-1e-9), OptionsError);
  EXPECT_THROW(validate_max_seconds(kNaN), OptionsError);
  try {
    validate_max_seconds(-2.0, "icm: ");
  } catch (const OptionsError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("icm: max_seconds must be >= 0", 0), 0u) << e.what();
  }
}

// ---------------------------------------------------------------------------
// Every iterative method of the registry (those with a max_seconds option).

bool has_option(const MethodInfo& info, const std::string& name) {
  for (const OptionInfo& o : info.options)
    if (o.name == name) return true;
  return false;
}

std::vector<Method> iterative_methods() {
  std::vector<Method> out;
  for (const MethodInfo& i : method_infos())
    if (has_option(i, "max_seconds")) out.push_back(i.method);
  return out;
}

// The option that caps a method's iterations, if it has one.
std::string iteration_limit_option(const MethodInfo& info) {
  for (const char* name : {"max_iter", "max_sweeps", "max_steps"})
    if (has_option(info, name)) return name;
  return "";
}

// `spec` with its callback and time limit set.
SolverSpec with_monitoring(const SolverSpec& spec, const IterationCallback& callback, double max_seconds) {
  SolverOptions options = spec.options();
  std::visit(
      [&](auto& o) {
        if constexpr (requires { o.callback; }) {
          o.callback = callback;
          o.max_seconds = max_seconds;
        }
      },
      options);
  return SolverSpec(spec.method(), options);
}

// A frustrated loopy model that no method finishes in a few iterations from
// its start (with tol=0 for the methods that have a tolerance), and a chain on
// which every method converges.
FactorGraph loopy_model() {
  test::ModelSpec s;
  s.labels = 4;
  s.scale = 3.0;
  s.seed = 17;
  return test::grid(8, 8, s);
}

// The defaults of `m`, with tol=0 where it has a tolerance.
SolverSpec slow_spec(Method m, MethodParams params = {}) {
  if (has_option(method_info(m), "tol")) params.emplace("tol", "0");
  return parse_solver_spec(m, params);
}

FactorGraph chain_model() {
  test::ModelSpec s;
  s.labels = 3;
  s.seed = 4;
  return test::chain(6, s);
}

TEST(IterativeMethods, AreTheOnesWithALoopAndAllHaveATimeLimit) {
  std::vector<std::string> names;
  for (Method m : iterative_methods()) names.push_back(to_string(m));
  EXPECT_EQ(names, (std::vector<std::string>{"icm", "greedy-icm", "lbp", "trw-s", "alpha-expansion", "alpha-beta-swap",
                                             "gibbs", "mean-field"}));
  for (const MethodInfo& i : method_infos()) {
    if (!has_option(i, "max_seconds")) continue;
    for (const OptionInfo& o : i.options) {
      if (o.name != "max_seconds") continue;
      EXPECT_EQ(o.kind, OptionKind::kReal) << i.name;
      EXPECT_EQ(o.default_value, "0") << i.name;
    }
  }
}

TEST(IterativeMethods, ValidateRejectsANegativeOrNaNTimeLimit) {
  for (Method m : iterative_methods()) {
    SCOPED_TRACE(to_string(m));
    EXPECT_THROW(parse_solver_spec(m, {{"max_seconds", "-1"}}), OptionsError);
    EXPECT_THROW(parse_solver_spec(m, {{"max_seconds", "nan"}}), OptionsError);
    EXPECT_NO_THROW(parse_solver_spec(m, {{"max_seconds", "inf"}}));
    EXPECT_NO_THROW(parse_solver_spec(m, {{"max_seconds", "0.25"}}));
    // NaN set directly in the Options (the parser never lets it through).
    EXPECT_THROW(with_monitoring(SolverSpec(m), {}, kNaN).validate(), OptionsError);
    EXPECT_THROW(with_monitoring(SolverSpec(m), {}, -0.5).validate(), OptionsError);
    try {
      parse_solver_spec(m, {{"max_seconds", "-1"}});
    } catch (const OptionsError& e) {
      EXPECT_NE(std::string(e.what()).find("max_seconds"), std::string::npos) << e.what();
    }
  }
}

TEST(IterativeMethods, ACallbackThatReturnsFalseAtIterationKEndsTheRunThere) {
  const FactorGraph g = loopy_model();
  for (Method m : iterative_methods()) {
    SCOPED_TRACE(to_string(m));
    const MapResult free_run = make_map_solver(slow_spec(m))->solve(g);
    for (int k : {1, 2}) {
      ASSERT_GE(free_run.iterations, k) << "the model is too easy for this test";
      std::vector<int> seen;
      const IterationCallback cb = [&](const IterationInfo& i) {
        seen.push_back(i.iteration);
        return i.iteration < k;
      };
      const MapResult r = make_map_solver(with_monitoring(slow_spec(m), cb, 0.0))->solve(g);
      std::vector<int> expected;
      for (int i = 1; i <= k; ++i) expected.push_back(i);
      EXPECT_EQ(seen, expected);
      expect_stopped(r, k, StopReason::kCallback);
      if (supports_marginals(m)) {
        seen.clear();
        const MarginalResult mr = make_marginal_solver(with_monitoring(slow_spec(m), cb, 0.0))->solve(g);
        EXPECT_EQ(seen, expected);
        expect_stopped(mr, k, StopReason::kCallback);
      }
    }
  }
}

TEST(IterativeMethods, AnIterationLimitReachedFirstIsNotConvergence) {
  const FactorGraph g = loopy_model();
  for (Method m : iterative_methods()) {
    SCOPED_TRACE(to_string(m));
    const MethodInfo info = method_info(m);
    const std::string limit = iteration_limit_option(info);
    if (limit.empty()) {
      // Gibbs has no convergence test: a run of its whole schedule is
      // complete, and reported as such, never as converged.
      ASSERT_EQ(m, Method::kGibbs);
      const MapResult r = make_map_solver(parse_solver_spec(m, {{"burn_in", "3"}, {"samples", "4"}}))->solve(g);
      EXPECT_EQ(r.iterations, 7);
      EXPECT_EQ(r.stop_reason, StopReason::kCompleted);
      EXPECT_FALSE(r.converged);
      continue;
    }
    const MapResult free_run = make_map_solver(slow_spec(m))->solve(g);
    ASSERT_GT(free_run.iterations, 1) << "the model is too easy for this test";
    // A cap below the iterations of the free run: the capped run is its
    // prefix, cut before it converged.
    for (int cap = 1; cap < std::min(free_run.iterations, 4); ++cap) {
      const MapResult r = make_map_solver(slow_spec(m, {{limit, std::to_string(cap)}}))->solve(g);
      expect_stopped(r, cap, StopReason::kIterationLimit);
    }
  }
}

TEST(IterativeMethods, AConvergedRunSaysSoAndItsCallbackSawEveryIteration) {
  const FactorGraph g = chain_model();
  for (Method m : iterative_methods()) {
    SCOPED_TRACE(to_string(m));
    std::vector<int> seen;
    const IterationCallback cb = [&](const IterationInfo& i) {
      seen.push_back(i.iteration);
      return true;
    };
    const MapResult r = make_map_solver(with_monitoring(SolverSpec(m), cb, kInf))->solve(g);
    const StopReason want = m == Method::kGibbs ? StopReason::kCompleted : StopReason::kConverged;
    EXPECT_EQ(r.stop_reason, want) << to_string(r.stop_reason);
    EXPECT_EQ(r.converged, m != Method::kGibbs);
    ASSERT_GE(r.iterations, 1);
    std::vector<int> expected;
    for (int i = 1; i <= r.iterations; ++i) expected.push_back(i);
    EXPECT_EQ(seen, expected);
    // The callback changes nothing of the result.
    const MapResult plain = make_map_solver(SolverSpec(m))->solve(g);
    EXPECT_EQ(plain.assignment, r.assignment);
    EXPECT_EQ(plain.iterations, r.iterations);
    EXPECT_EQ(plain.stop_reason, r.stop_reason);
  }
}

TEST(IterativeMethods, ATimeLimitOfAlmostZeroStopsAfterTheFirstIteration) {
  const FactorGraph g = loopy_model();
  // The smallest positive limit: any iteration takes longer.
  const double limit = std::numeric_limits<double>::denorm_min();
  for (Method m : iterative_methods()) {
    SCOPED_TRACE(to_string(m));
    const MapResult free_run = make_map_solver(slow_spec(m))->solve(g);
    ASSERT_GT(free_run.iterations, 1) << "the model is too easy for this test";
    std::vector<int> seen;
    const IterationCallback cb = [&](const IterationInfo& i) {
      seen.push_back(i.iteration);
      return true;
    };
    const MapResult r = make_map_solver(with_monitoring(slow_spec(m), cb, limit))->solve(g);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_EQ(seen, (std::vector<int>{1}));
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.stop_reason, StopReason::kTimeLimit);
    const MapResult unset = make_map_solver(slow_spec(m, {{"max_seconds", "1e-300"}}))->solve(g);
    EXPECT_EQ(unset.iterations, 1);
    EXPECT_EQ(unset.stop_reason, StopReason::kTimeLimit);
    if (supports_marginals(m)) {
      const MarginalResult mr = make_marginal_solver(with_monitoring(slow_spec(m), {}, limit))->solve(g);
      expect_stopped(mr, 1, StopReason::kTimeLimit);
    }
  }
}

// ---------------------------------------------------------------------------
// The methods that do not iterate say how they ended too.

TEST(SinglePassMethods, ReportExactOrSinglePass) {
  const FactorGraph g = chain_model();
  for (Method m : {Method::kBruteForce, Method::kJunctionTree}) {
    SCOPED_TRACE(to_string(m));
    const MapResult r = make_map_solver(SolverSpec(m))->solve(g);
    EXPECT_EQ(r.stop_reason, StopReason::kExact);
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.iterations, 1);
    const MarginalResult mr = make_marginal_solver(SolverSpec(m))->solve(g);
    EXPECT_EQ(mr.stop_reason, StopReason::kExact);
    EXPECT_TRUE(mr.converged);
  }
  // Graph cut: exact on a submodular binary model (attractive Potts terms),
  // a single pass without a guarantee once a term is truncated.
  FactorGraph sub;
  sub.add_variables(3, 2);
  Eigen::MatrixXd attract(2, 2), repel(2, 2);
  attract << 1.0, 0.0, 0.0, 1.0;  // log-potentials: equal labels preferred
  repel << 0.0, 1.0, 1.0, 0.0;
  sub.add_pairwise(0, 1, attract);
  sub.add_pairwise(1, 2, attract);
  const MapResult exact = make_map_solver(SolverSpec(Method::kGraphCut))->solve(sub);
  EXPECT_EQ(exact.truncated_terms, 0);
  EXPECT_EQ(exact.stop_reason, StopReason::kExact);
  EXPECT_TRUE(exact.converged);
  sub.add_pairwise(0, 2, repel);
  const MapResult cut =
      make_map_solver(parse_solver_spec(Method::kGraphCut, {{"non_submodular", "truncate"}}))->solve(sub);
  EXPECT_GT(cut.truncated_terms, 0);
  EXPECT_EQ(cut.stop_reason, StopReason::kSinglePass);
  EXPECT_FALSE(cut.converged);
}

TEST(MeanField, ReportsFailureWhenNoStateHasNonZeroProbability) {
  FactorGraph g;
  g.add_variables(2, 2);
  const double z = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd impossible(2, 2);
  impossible << z, z, z, z;
  g.add_pairwise(0, 1, impossible);
  const MarginalResult r = make_marginal_solver(SolverSpec(Method::kMeanField))->solve(g);
  ASSERT_TRUE(r.log_z.has_value());
  EXPECT_EQ(*r.log_z, z);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.stop_reason, StopReason::kFailed);
}

}  // namespace
}  // namespace pgm
