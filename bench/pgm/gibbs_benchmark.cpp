// Gibbs sampling on the scene-graph CRF (20 nodes, 9 labels, 60 edges) and
// the 100x100 grids (K = 2, 5) of bench_models.hpp: "per_sweep" is seconds
// per sweep (every variable redrawn once, Rao-Blackwellised marginals and
// factor counts updated), without burn-in; plus scaling with the grid side.

#include <benchmark/benchmark.h>

#include "bench_models.hpp"
#include "pgm/gibbs.hpp"

namespace {

using namespace pgm;

Gibbs fixed_sweeps(int sweeps) {
  Gibbs::Options o;
  o.burn_in = 0;
  o.num_samples = sweeps;
  o.seed = 1;
  return Gibbs(o);
}

void per_sweep(benchmark::State& state, int sweeps) {
  state.counters["per_sweep"] = benchmark::Counter(
      static_cast<double>(sweeps), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_GibbsSceneGraph(benchmark::State& state) {
  const FactorGraph g = bench::scene_graph_crf(1);
  const int sweeps = 1000;
  const Gibbs gibbs = fixed_sweeps(sweeps);
  for (auto _ : state) benchmark::DoNotOptimize(gibbs.solve_marginals(g).variable_beliefs.data());
  per_sweep(state, sweeps);
}
BENCHMARK(BM_GibbsSceneGraph)->Unit(benchmark::kMillisecond);

void BM_GibbsGrid100(benchmark::State& state) {
  const FactorGraph g = bench::grid(100, 100, static_cast<int>(state.range(0)), 3);
  const int sweeps = 10;
  const Gibbs gibbs = fixed_sweeps(sweeps);
  for (auto _ : state) benchmark::DoNotOptimize(gibbs.solve_marginals(g).variable_beliefs.data());
  per_sweep(state, sweeps);
}
BENCHMARK(BM_GibbsGrid100)->ArgName("K")->Arg(2)->Arg(5)->Unit(benchmark::kMillisecond);

void BM_GibbsGridScaling(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const FactorGraph g = bench::grid(side, side, 5, 3);
  const Gibbs gibbs = fixed_sweeps(5);
  for (auto _ : state) benchmark::DoNotOptimize(gibbs.solve_marginals(g).variable_beliefs.data());
  state.SetComplexityN(side * side);
  state.SetItemsProcessed(state.iterations() * side * side * 5);
}
BENCHMARK(BM_GibbsGridScaling)
    ->RangeMultiplier(2)
    ->Range(16, 128)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);

}  // namespace
