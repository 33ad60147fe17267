// Pseudo-likelihood objective + gradient evaluations as the dataset grows:
// scene graphs of 20 nodes, 9 classes, 8 node and 6 edge features (the size
// UPGMpp was measured at, about 110 us per graph and evaluation).
// items_per_second is graphs per second; 1e6 / items_per_second is the time
// per graph and evaluation in microseconds.
#include <benchmark/benchmark.h>

#include <vector>

#include "crf_bench_data.hpp"
#include "pgm/crf_dataset.hpp"
#include "pgm/pseudo_likelihood.hpp"

namespace {

void run(benchmark::State& state, double context_range, int threads) {
  pgm_bench::SceneShape shape;
  shape.context_range = context_range;
  shape.gibbs_sweeps = 2;  // labels need not be well mixed to time the objective
  const int n = static_cast<int>(state.range(0));
  const auto data = pgm_bench::make_scenes(shape, n, 7);
  pgm::CrfModel model = pgm_bench::shape_model(shape);
  pgm::fit_standardization(model, data);
  pgm::PseudoLikelihoodOptions o;
  o.num_threads = threads;
  const pgm::PseudoLikelihood pl(model, data, o);
  std::vector<double> w(static_cast<std::size_t>(pl.num_parameters()), 0.01);
  std::vector<double> grad(w.size());
  std::size_t edges = 0;
  for (const auto& g : data) edges += g.graph.edges.size();
  for (auto _ : state) {
    benchmark::DoNotOptimize(pl.evaluate(w, grad));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetComplexityN(n);
  state.counters["edges_per_graph"] = static_cast<double>(edges) / n;
  state.counters["weights"] = static_cast<double>(pl.num_parameters());
}

// Context range 0.35 m on a 1 m table: about 6 neighbours per node (~60 edges).
void BM_PseudoLikelihood_1Thread(benchmark::State& state) { run(state, 0.35, 1); }
void BM_PseudoLikelihood_2Threads(benchmark::State& state) { run(state, 0.35, 2); }
// Every pair related (190 edges per graph): the worst case for a scene graph of 20 nodes.
void BM_PseudoLikelihood_Complete_1Thread(benchmark::State& state) { run(state, 10.0, 1); }

BENCHMARK(BM_PseudoLikelihood_1Thread)
    ->RangeMultiplier(4)
    ->Range(16, 4096)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);
// Wall time: the CPU time of the main thread alone would hide the worker's share.
BENCHMARK(BM_PseudoLikelihood_2Threads)
    ->RangeMultiplier(4)
    ->Range(16, 4096)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_PseudoLikelihood_Complete_1Thread)
    ->RangeMultiplier(4)
    ->Range(16, 4096)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);

}  // namespace
