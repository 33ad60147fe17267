// TRW-S on the scene-graph CRF (20 nodes, 9 labels, 60 edges) and on the
// 100x100 grids (K = 2, 5) of bench_models.hpp, plus scaling with the grid
// side. "per_iter" is seconds per iteration (forward pass, backward pass,
// labelling and lower bound); "gap" is energy minus lower bound at the end.
// Times include flattening the factor graph into the pairwise model.

#include <benchmark/benchmark.h>

#include <vector>

#include "bench_models.hpp"
#include "pgm/trw_s.hpp"

namespace {

using namespace pgm;

void report(benchmark::State& state, const MapResult& r, int iterations_per_solve) {
  state.counters["energy"] = r.energy;
  state.counters["bound"] = r.lower_bound.value_or(0.0);
  state.counters["gap"] = r.energy - r.lower_bound.value_or(0.0);
  state.counters["per_iter"] =
      benchmark::Counter(static_cast<double>(iterations_per_solve),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// A complete solve per scene graph (default options: up to 100 iterations,
// tolerance 1e-6), over a pool of 32 seeded graphs.
void BM_TrwSSceneGraphSolve(benchmark::State& state) {
  std::vector<FactorGraph> pool;
  for (std::uint64_t s = 1; s <= 32; ++s) pool.push_back(bench::scene_graph_crf(s));
  const TrwS trws;
  std::size_t k = 0;
  long its = 0;
  double gap = 0.0;
  for (auto _ : state) {
    const MapResult r = trws.solve(pool[k++ % pool.size()]);
    its += r.iterations;
    gap += r.energy - *r.lower_bound;
    benchmark::DoNotOptimize(r.energy);
  }
  state.counters["iterations"] = static_cast<double>(its) / static_cast<double>(state.iterations());
  state.counters["mean_gap"] = gap / static_cast<double>(state.iterations());
}
BENCHMARK(BM_TrwSSceneGraphSolve);

// Fixed number of iterations (tolerance 0) on the 100x100 grid, arg: labels.
void BM_TrwSGrid100(benchmark::State& state) {
  const FactorGraph g = bench::grid(100, 100, static_cast<int>(state.range(0)), 3);
  TrwS::Options o;
  o.max_iterations = 10;
  o.tolerance = 0.0;
  const TrwS trws(o);
  MapResult r;
  for (auto _ : state) {
    r = trws.solve(g);
    benchmark::DoNotOptimize(r.energy);
  }
  report(state, r, r.iterations);
}
BENCHMARK(BM_TrwSGrid100)->ArgName("K")->Arg(2)->Arg(5)->Unit(benchmark::kMillisecond);

// Scaling with the number of variables: side x side grids, K = 5, 5 iterations.
void BM_TrwSGridScaling(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const FactorGraph g = bench::grid(side, side, 5, 3);
  TrwS::Options o;
  o.max_iterations = 5;
  o.tolerance = 0.0;
  const TrwS trws(o);
  for (auto _ : state) benchmark::DoNotOptimize(trws.solve(g).energy);
  state.SetComplexityN(side * side);
  state.SetItemsProcessed(state.iterations() * side * side * 5);
}
BENCHMARK(BM_TrwSGridScaling)
    ->RangeMultiplier(2)
    ->Range(16, 128)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);

}  // namespace
