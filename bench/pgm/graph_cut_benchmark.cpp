// Graph cuts (Boost's Boykov-Kolmogorov max-flow): one exact cut on a binary
// Potts 100x100 grid, and alpha-expansion / alpha-beta swap to convergence on
// the scene-graph CRF (20 nodes, 9 labels, 60 edges) and the 100x100 grids
// (K = 2, 5) of bench_models.hpp. Those models have random N(0, 1) pairwise
// log-potentials, which are not metric: the moves are truncated
// ("truncated" counter = truncated terms per solve). The Potts variants use
// the same unaries with Potts energies w ~ U(0, 1) (metric, no truncation).
// Times include flattening the factor graph into the pairwise model.

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench_models.hpp"
#include "pgm/alpha_beta_swap.hpp"
#include "pgm/alpha_expansion.hpp"
#include "pgm/graph_cut.hpp"

namespace {

using namespace pgm;

// rows x cols grid with N(0, 1) unaries and Potts energies w ~ U(0, max_w).
FactorGraph potts_grid(int rows, int cols, int labels, std::uint64_t seed, double max_w = 1.0) {
  std::mt19937_64 rng(seed);
  FactorGraph g;
  g.add_variables(rows * cols, labels);
  bench::add_random_unaries(g, labels, rng);
  std::uniform_real_distribution<double> w(0.0, max_w);
  auto add = [&](int i, int j) {
    Eigen::MatrixXd t = Eigen::MatrixXd::Constant(labels, labels, -w(rng));
    t.diagonal().setZero();
    g.add_pairwise(i, j, t);
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int v = r * cols + c;
      if (c + 1 < cols) add(v, v + 1);
      if (r + 1 < rows) add(v, v + cols);
    }
  }
  return g;
}

FactorGraph model(int which, int labels) {
  switch (which) {
    case 0: return bench::scene_graph_crf(1);
    case 1: return bench::grid(100, 100, labels, 3);
    default: return potts_grid(100, 100, labels, 3);
  }
}

void report(benchmark::State& state, const GraphCutResult& r) {
  state.counters["energy"] = r.energy;
  state.counters["sweeps"] = r.iterations;
  state.counters["cuts"] = r.cuts;
  state.counters["truncated"] = r.truncated_terms;
}

void BM_GraphCutBinaryPotts(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const FactorGraph g = potts_grid(side, side, 2, 3);
  const GraphCut cut;
  GraphCutResult r;
  for (auto _ : state) {
    r = cut.run(g);
    benchmark::DoNotOptimize(r.energy);
  }
  report(state, r);
  state.SetComplexityN(side * side);
}
BENCHMARK(BM_GraphCutBinaryPotts)->RangeMultiplier(2)->Range(25, 200)->Complexity()->Unit(benchmark::kMillisecond);

// args: model (0 scene graph, 1 random grid 100x100, 2 Potts grid 100x100), labels
void BM_AlphaExpansion(benchmark::State& state) {
  const FactorGraph g = model(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const AlphaExpansion solver;
  GraphCutResult r;
  for (auto _ : state) {
    r = solver.run(g);
    benchmark::DoNotOptimize(r.energy);
  }
  report(state, r);
}
BENCHMARK(BM_AlphaExpansion)
    ->ArgNames({"model", "K"})
    ->Args({0, 9})
    ->Args({1, 2})
    ->Args({1, 5})
    ->Args({2, 2})
    ->Args({2, 5})
    ->Unit(benchmark::kMillisecond);

void BM_AlphaBetaSwap(benchmark::State& state) {
  const FactorGraph g = model(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const AlphaBetaSwap solver;
  GraphCutResult r;
  for (auto _ : state) {
    r = solver.run(g);
    benchmark::DoNotOptimize(r.energy);
  }
  report(state, r);
}
BENCHMARK(BM_AlphaBetaSwap)
    ->ArgNames({"model", "K"})
    ->Args({0, 9})
    ->Args({1, 2})
    ->Args({1, 5})
    ->Args({2, 2})
    ->Args({2, 5})
    ->Unit(benchmark::kMillisecond);

}  // namespace
