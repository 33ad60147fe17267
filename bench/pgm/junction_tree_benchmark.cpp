// Exact inference and model-file parsing: junction tree on grids (cost grows
// with the width) and chains (linear in length), brute force by state count,
// UAI/.fg parsing throughput.
#include <benchmark/benchmark.h>

#include <sstream>

#include "bench_models.hpp"
#include "pgm/brute_force.hpp"
#include "pgm/fg_format.hpp"
#include "pgm/junction_tree.hpp"
#include "pgm/uai_format.hpp"

namespace {

using pgm::bench::grid;
using pgm::bench::random_graph;

void set_clique_counters(benchmark::State& state, const pgm::FactorGraph& g) {
  const pgm::JunctionTreeStructure s = pgm::JunctionTree().structure(g);
  state.counters["width"] = s.width();
  state.counters["clique_states"] = static_cast<double>(s.total_clique_states);
  state.counters["states_per_s"] =
      benchmark::Counter(static_cast<double>(s.total_clique_states), benchmark::Counter::kIsIterationInvariantRate);
}

// L x L binary grid: min-fill width grows with L.
void BM_JunctionTreeMarginalsGrid(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const pgm::FactorGraph g = grid(side, side, 2, 1);
  const pgm::JunctionTree jt;
  for (auto _ : state) benchmark::DoNotOptimize(jt.solve_marginals(g));
  set_clique_counters(state, g);
}
BENCHMARK(BM_JunctionTreeMarginalsGrid)->DenseRange(4, 12, 2)->Unit(benchmark::kMillisecond);

void BM_JunctionTreeMapGrid(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const pgm::FactorGraph g = grid(side, side, 2, 1);
  const pgm::JunctionTree jt;
  for (auto _ : state) benchmark::DoNotOptimize(jt.solve_map(g));
  set_clique_counters(state, g);
}
BENCHMARK(BM_JunctionTreeMapGrid)->DenseRange(4, 12, 2)->Unit(benchmark::kMillisecond);

// Chain of n variables with 9 labels: width 1, linear in n.
void BM_JunctionTreeMarginalsChain(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const pgm::FactorGraph g = random_graph(n, n - 1, 9, 2);
  const pgm::JunctionTree jt;
  for (auto _ : state) benchmark::DoNotOptimize(jt.solve_marginals(g));
  state.SetComplexityN(n);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_JunctionTreeMarginalsChain)->RangeMultiplier(4)->Range(64, 16384)->Complexity();

// Brute force over 2^n joint states of a binary chain.
void BM_BruteForceMarginals(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const pgm::FactorGraph g = random_graph(n, n - 1, 2, 3);
  const pgm::BruteForce bf;
  for (auto _ : state) benchmark::DoNotOptimize(bf.solve_marginals(g));
  state.SetComplexityN(std::int64_t{1} << n);
  state.SetItemsProcessed(state.iterations() * (std::int64_t{1} << n));
}
BENCHMARK(BM_BruteForceMarginals)->DenseRange(8, 18, 2)->Unit(benchmark::kMillisecond);

// Parsing a 100 x 100 grid with 4 labels from memory.
void BM_ParseUai(benchmark::State& state) {
  std::ostringstream out;
  pgm::write_uai(grid(100, 100, 4, 4), out, "grid.uai");
  const std::string text = out.str();
  for (auto _ : state) {
    std::istringstream in(text);
    benchmark::DoNotOptimize(pgm::parse_uai(in, "grid.uai"));
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_ParseUai)->Unit(benchmark::kMillisecond);

void BM_ParseFg(benchmark::State& state) {
  std::ostringstream out;
  pgm::write_fg(grid(100, 100, 4, 4), {}, out, "grid.fg");
  const std::string text = out.str();
  for (auto _ : state) {
    std::istringstream in(text);
    benchmark::DoNotOptimize(pgm::parse_fg(in, "grid.fg"));
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_ParseFg)->Unit(benchmark::kMillisecond);

}  // namespace
