// Loopy BP: one sweep of the scene-graph CRF (20 nodes, 9 labels, 60 edges),
// sum-product passes on 100x100 grids (K = 2, 5) for every schedule, and
// scaling with variables, edges and labels. "per_sweep" counters are seconds
// per message pass (every message updated once), setup amortised over
// `sweeps` passes with the tolerance at 0 so no run stops early.

#include <benchmark/benchmark.h>

#include <ctime>
#include <vector>

#include "bench_models.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/pairwise_model.hpp"

namespace {

// CPU time of the calling thread.
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

using namespace pgm;

LoopyBp fixed_sweeps(int sweeps, BpSchedule s, BpSemiring semiring = BpSemiring::kSumProduct) {
  LoopyBp::Options o;
  o.schedule = s;
  o.semiring = semiring;
  o.tolerance = 0.0;
  o.max_iterations = sweeps;
  return LoopyBp(o);
}

void per_sweep(benchmark::State& state, int sweeps) {
  state.counters["per_sweep"] = benchmark::Counter(
      static_cast<double>(sweeps), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// args: schedule, semiring (0 sum, 1 max)
void BM_LbpSceneGraphSweep(benchmark::State& state) {
  const PairwiseModel m = PairwiseModel::from(bench::scene_graph_crf(1));
  const int sweeps = 100;
  const LoopyBp bp = fixed_sweeps(sweeps, static_cast<BpSchedule>(state.range(0)),
                                  state.range(1) ? BpSemiring::kMaxProduct : BpSemiring::kSumProduct);
  for (auto _ : state) benchmark::DoNotOptimize(bp.solve_marginals(m).variable_beliefs.data());
  per_sweep(state, sweeps);
}
BENCHMARK(BM_LbpSceneGraphSweep)->ArgNames({"schedule", "max"})->Args({0, 0})->Args({1, 0})->Args({2, 0})->Args({1, 1});

// The sweeps alone, without the setup of a solve (exp-tables, message
// buffers) and its end (beliefs, Bethe log Z): the CPU time of this thread
// from the end of the first sweep to the end of the last, through the
// per-sweep callback (CPU time, as every other figure of benchmarks.md).
void BM_LbpSceneGraphSweepOnly(benchmark::State& state) {
  const PairwiseModel m = PairwiseModel::from(bench::scene_graph_crf(1));
  const int sweeps = 101;
  LoopyBp::Options o;
  o.schedule = static_cast<BpSchedule>(state.range(0));
  o.semiring = state.range(1) ? BpSemiring::kMaxProduct : BpSemiring::kSumProduct;
  o.tolerance = 0.0;
  o.max_iterations = sweeps;
  double first = 0.0, last = 0.0;
  o.callback = [&](const IterationInfo& info) {
    if (info.iteration == 1) first = thread_cpu_seconds();
    if (info.iteration == sweeps) last = thread_cpu_seconds();
    return true;
  };
  const LoopyBp bp(o);
  for (auto _ : state) {
    benchmark::DoNotOptimize(bp.solve_marginals(m).variable_beliefs.data());
    state.SetIterationTime(last - first);
  }
  per_sweep(state, sweeps - 1);
}
BENCHMARK(BM_LbpSceneGraphSweepOnly)
    ->ArgNames({"schedule", "max"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({1, 1})
    ->UseManualTime();

// A complete solve (to tolerance 1e-9) per scene graph, as the anchoring system runs it.
void BM_LbpSceneGraphSolve(benchmark::State& state) {
  std::vector<PairwiseModel> pool;
  for (std::uint64_t s = 1; s <= 32; ++s) pool.push_back(PairwiseModel::from(bench::scene_graph_crf(s)));
  LoopyBp::Options o;
  o.schedule = static_cast<BpSchedule>(state.range(0));
  o.max_iterations = 200;
  const LoopyBp bp(o);
  std::size_t k = 0;
  long its = 0;
  for (auto _ : state) {
    const MarginalResult r = bp.solve_marginals(pool[k++ % pool.size()]);
    its += r.iterations;
    benchmark::DoNotOptimize(r.log_z);
  }
  state.counters["iterations"] = static_cast<double>(its) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_LbpSceneGraphSolve)->ArgName("schedule")->Arg(0)->Arg(1)->Arg(2);

// 100x100 grid, args: labels, schedule. Couplings N(0, 1) as the unaries.
void BM_LbpGrid100(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const PairwiseModel m = PairwiseModel::from(bench::grid(100, 100, k, 3));
  const int sweeps = 10;
  const LoopyBp bp = fixed_sweeps(sweeps, static_cast<BpSchedule>(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(bp.solve_marginals(m).variable_beliefs.data());
  per_sweep(state, sweeps);
}
BENCHMARK(BM_LbpGrid100)
    ->ArgNames({"K", "schedule"})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Args({2, 2})
    ->Args({5, 0})
    ->Args({5, 1})
    ->Args({5, 2})
    ->Unit(benchmark::kMillisecond);

// The log-domain general path on the same grid (fast path off), K = 2 and 5.
void BM_LbpGrid100LogDomain(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const FactorGraph g = bench::grid(100, 100, k, 3);
  const int sweeps = 5;
  LoopyBp::Options o;
  o.schedule = BpSchedule::kSequential;
  o.tolerance = 0.0;
  o.max_iterations = sweeps;
  o.pairwise_fast_path = false;
  const LoopyBp bp(o);
  for (auto _ : state) benchmark::DoNotOptimize(bp.solve_marginals(g).variable_beliefs.data());
  per_sweep(state, sweeps);
}
BENCHMARK(BM_LbpGrid100LogDomain)->ArgName("K")->Arg(2)->Arg(5)->Unit(benchmark::kMillisecond);

// Square grids of growing size, 5 labels, sequential.
void BM_LbpSweepVariables(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const PairwiseModel m = PairwiseModel::from(bench::grid(side, side, 5, 3));
  const int sweeps = 10;
  const LoopyBp bp = fixed_sweeps(sweeps, BpSchedule::kSequential);
  for (auto _ : state) benchmark::DoNotOptimize(bp.solve_marginals(m).variable_beliefs.data());
  per_sweep(state, sweeps);
  state.SetComplexityN(static_cast<benchmark::IterationCount>(side) * side);
}
BENCHMARK(BM_LbpSweepVariables)
    ->RangeMultiplier(2)
    ->Range(8, 256)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMicrosecond);

// 200 variables, growing edge count, 5 labels.
void BM_LbpSweepEdges(benchmark::State& state) {
  const int e = static_cast<int>(state.range(0));
  const PairwiseModel m = PairwiseModel::from(bench::random_graph(200, e, 5, 3, 0.3));
  const int sweeps = 10;
  const LoopyBp bp = fixed_sweeps(sweeps, BpSchedule::kSequential);
  for (auto _ : state) benchmark::DoNotOptimize(bp.solve_marginals(m).variable_beliefs.data());
  per_sweep(state, sweeps);
  state.SetComplexityN(e);
}
BENCHMARK(BM_LbpSweepEdges)
    ->RangeMultiplier(2)
    ->Range(256, 8192)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMicrosecond);

// 20 variables, 60 edges, growing label count: O(K^2) per message.
void BM_LbpSweepLabels(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const PairwiseModel m = PairwiseModel::from(bench::random_graph(20, 60, k, 3));
  const int sweeps = 20;
  const LoopyBp bp = fixed_sweeps(sweeps, BpSchedule::kSequential);
  for (auto _ : state) benchmark::DoNotOptimize(bp.solve_marginals(m).variable_beliefs.data());
  per_sweep(state, sweeps);
  state.SetComplexityN(k);
}
BENCHMARK(BM_LbpSweepLabels)
    ->RangeMultiplier(2)
    ->Range(2, 64)
    ->Complexity(benchmark::oNSquared)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
