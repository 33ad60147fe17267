// ICM and greedy ICM: time per scene-graph CRF (20 nodes, 9 labels, 60 edges),
// and scaling with variables, edges and labels.

#include <benchmark/benchmark.h>

#include <vector>

#include "bench_models.hpp"
#include "pgm/greedy_icm.hpp"
#include "pgm/icm.hpp"
#include "pgm/pairwise_model.hpp"

namespace {

using namespace pgm;

// A pool of different graphs so the figure is not one lucky instance.
std::vector<PairwiseModel> scene_graph_pool() {
  std::vector<PairwiseModel> pool;
  for (std::uint64_t s = 1; s <= 64; ++s) pool.push_back(PairwiseModel::from(bench::scene_graph_crf(s)));
  return pool;
}

void BM_IcmSceneGraph(benchmark::State& state) {
  const auto pool = scene_graph_pool();
  const Icm icm;
  std::size_t k = 0;
  long sweeps = 0;
  for (auto _ : state) {
    const MapResult r = icm.solve(pool[k++ % pool.size()]);
    sweeps += r.iterations;
    benchmark::DoNotOptimize(r.energy);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["sweeps_per_graph"] = static_cast<double>(sweeps) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_IcmSceneGraph);

// Including the flattening of the FactorGraph into the pairwise view.
void BM_IcmSceneGraphFromFactorGraph(benchmark::State& state) {
  std::vector<FactorGraph> pool;
  for (std::uint64_t s = 1; s <= 64; ++s) pool.push_back(bench::scene_graph_crf(s));
  const Icm icm;
  std::size_t k = 0;
  for (auto _ : state) {
    const MapResult r = icm.solve(pool[k++ % pool.size()]);
    benchmark::DoNotOptimize(r.energy);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_IcmSceneGraphFromFactorGraph);

void BM_IcmSceneGraphRestarts(benchmark::State& state) {
  const auto pool = scene_graph_pool();
  Icm::Options o;
  o.restarts = static_cast<int>(state.range(0));
  const Icm icm(o);
  std::size_t k = 0;
  for (auto _ : state) {
    const MapResult r = icm.solve(pool[k++ % pool.size()]);
    benchmark::DoNotOptimize(r.energy);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_IcmSceneGraphRestarts)->Arg(4)->Arg(16);

void BM_GreedyIcmSceneGraph(benchmark::State& state) {
  const auto pool = scene_graph_pool();
  const GreedyIcm icm;
  std::size_t k = 0;
  for (auto _ : state) {
    const MapResult r = icm.solve(pool[k++ % pool.size()]);
    benchmark::DoNotOptimize(r.energy);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GreedyIcmSceneGraph);

// One ICM sweep per iteration on a random graph: variables n, edges 3n, 9 labels.
void BM_IcmSweepVariables(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const PairwiseModel m = PairwiseModel::from(bench::random_graph(n, 3 * n, 9, 7));
  Icm::Options o;
  o.max_sweeps = 1;
  o.start = IcmStart::kRandom;
  const Icm icm(o);
  for (auto _ : state) benchmark::DoNotOptimize(icm.solve(m).energy);
  state.SetComplexityN(n);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_IcmSweepVariables)->RangeMultiplier(4)->Range(16, 16384)->Complexity(benchmark::oN);

// 100 variables, growing edge count, 9 labels.
void BM_IcmSweepEdges(benchmark::State& state) {
  const int e = static_cast<int>(state.range(0));
  const PairwiseModel m = PairwiseModel::from(bench::random_graph(100, e, 9, 7));
  Icm::Options o;
  o.max_sweeps = 1;
  o.start = IcmStart::kRandom;
  const Icm icm(o);
  for (auto _ : state) benchmark::DoNotOptimize(icm.solve(m).energy);
  state.SetComplexityN(e);
}
BENCHMARK(BM_IcmSweepEdges)->RangeMultiplier(2)->Range(128, 4096)->Complexity(benchmark::oN);

// 20 variables, 60 edges, growing label count.
void BM_IcmSweepLabels(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const PairwiseModel m = PairwiseModel::from(bench::random_graph(20, 60, k, 7));
  Icm::Options o;
  o.max_sweeps = 1;
  o.start = IcmStart::kRandom;
  const Icm icm(o);
  for (auto _ : state) benchmark::DoNotOptimize(icm.solve(m).energy);
  state.SetComplexityN(k);
}
BENCHMARK(BM_IcmSweepLabels)->RangeMultiplier(2)->Range(2, 64)->Complexity(benchmark::oN);

}  // namespace
