// Naive mean field on the scene-graph CRF (20 nodes, 9 labels, 60 edges) and
// the 100x100 grids (K = 2, 5) of bench_models.hpp: "per_sweep" is seconds
// per coordinate-ascent sweep (tolerance 0, fixed sweeps; the evidence lower
// bound and factor beliefs computed once at the end), a complete solve per
// scene graph, and scaling with the grid side.

#include <benchmark/benchmark.h>

#include <vector>

#include "bench_models.hpp"
#include "pgm/mean_field.hpp"

namespace {

using namespace pgm;

MeanField fixed_sweeps(int sweeps) {
  MeanField::Options o;
  o.max_iterations = sweeps;
  o.tolerance = 0.0;
  return MeanField(o);
}

void per_sweep(benchmark::State& state, int sweeps) {
  state.counters["per_sweep"] = benchmark::Counter(
      static_cast<double>(sweeps), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_MeanFieldSceneGraphSweep(benchmark::State& state) {
  const FactorGraph g = bench::scene_graph_crf(1);
  const int sweeps = 100;
  const MeanField mf = fixed_sweeps(sweeps);
  for (auto _ : state) benchmark::DoNotOptimize(mf.solve_marginals(g).log_z);
  per_sweep(state, sweeps);
}
BENCHMARK(BM_MeanFieldSceneGraphSweep);

// Default options (tolerance 1e-9, up to 1000 sweeps) over 32 seeded graphs.
void BM_MeanFieldSceneGraphSolve(benchmark::State& state) {
  std::vector<FactorGraph> pool;
  for (std::uint64_t s = 1; s <= 32; ++s) pool.push_back(bench::scene_graph_crf(s));
  const MeanField mf;
  std::size_t k = 0;
  long its = 0;
  for (auto _ : state) {
    const MarginalResult r = mf.solve_marginals(pool[k++ % pool.size()]);
    its += r.iterations;
    benchmark::DoNotOptimize(r.log_z);
  }
  state.counters["iterations"] = static_cast<double>(its) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_MeanFieldSceneGraphSolve);

void BM_MeanFieldGrid100(benchmark::State& state) {
  const FactorGraph g = bench::grid(100, 100, static_cast<int>(state.range(0)), 3);
  const int sweeps = 10;
  const MeanField mf = fixed_sweeps(sweeps);
  for (auto _ : state) benchmark::DoNotOptimize(mf.solve_marginals(g).log_z);
  per_sweep(state, sweeps);
}
BENCHMARK(BM_MeanFieldGrid100)->ArgName("K")->Arg(2)->Arg(5)->Unit(benchmark::kMillisecond);

void BM_MeanFieldGridScaling(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const FactorGraph g = bench::grid(side, side, 5, 3);
  const MeanField mf = fixed_sweeps(5);
  for (auto _ : state) benchmark::DoNotOptimize(mf.solve_marginals(g).log_z);
  state.SetComplexityN(side * side);
  state.SetItemsProcessed(state.iterations() * side * side * 5);
}
BENCHMARK(BM_MeanFieldGridScaling)
    ->RangeMultiplier(2)
    ->Range(16, 128)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);

}  // namespace
