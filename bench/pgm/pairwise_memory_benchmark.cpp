// Memory of the pairwise form of a large grid (1000 x 1000, K = 2, about 2
// million edges) and of one solve on it, in bytes per edge:
//  - peak_heap_per_edge: the largest number of bytes held on the heap at once
//    while the iteration ran, above what was held when it started, counted by
//    this program's replacement of the global operator new / delete (usable
//    sizes, so allocator rounding is in, its bookkeeping is not);
//  - held_heap_per_edge: bytes still held when the iteration ended (the
//    model, for the build cases);
//  - maxrss_growth_per_edge: the process's peak resident set (getrusage
//    ru_maxrss) above its resident set when the benchmark started; meaningful
//    only for the first benchmark of a process (run one case per process with
//    --benchmark_filter), since ru_maxrss never goes down.
// Timings are of a single iteration each and are not the point here.

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <sys/resource.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "bench_models.hpp"
#include "pgm/icm.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/trw_s.hpp"

namespace {

std::atomic<long long> g_held{0};
std::atomic<long long> g_peak{0};

void* counted_alloc(std::size_t size, std::size_t align) {
  void* p = align > alignof(std::max_align_t) ? std::aligned_alloc(align, (size + align - 1) / align * align)
                                              : std::malloc(size ? size : 1);
  if (!p) throw std::bad_alloc();
  const long long now = g_held.fetch_add(static_cast<long long>(malloc_usable_size(p)), std::memory_order_relaxed) +
                        static_cast<long long>(malloc_usable_size(p));
  long long peak = g_peak.load(std::memory_order_relaxed);
  while (now > peak && !g_peak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {}
  return p;
}

void counted_free(void* p) {
  if (!p) return;
  g_held.fetch_sub(static_cast<long long>(malloc_usable_size(p)), std::memory_order_relaxed);
  std::free(p);
}

}  // namespace

void* operator new(std::size_t size) { return counted_alloc(size, 0); }
void* operator new[](std::size_t size) { return counted_alloc(size, 0); }
void* operator new(std::size_t size, std::align_val_t a) { return counted_alloc(size, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t size, std::align_val_t a) { return counted_alloc(size, static_cast<std::size_t>(a)); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(size, 0);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(size, 0);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { counted_free(p); }
void operator delete[](void* p) noexcept { counted_free(p); }
void operator delete(void* p, std::size_t) noexcept { counted_free(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { counted_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { counted_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { counted_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { counted_free(p); }

namespace {

using namespace pgm;

constexpr int kLabels = 2;

long long resident_bytes() {
  long long pages_total = 0, pages_resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%lld %lld", &pages_total, &pages_resident) != 2) pages_resident = 0;
    std::fclose(f);
  }
  return pages_resident * 4096;
}

long long peak_resident_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<long long>(u.ru_maxrss) * 1024;
}

// Measures the heap of each iteration from its start; `edges` scales the counters.
class HeapMeter {
 public:
  explicit HeapMeter(benchmark::State& state) : state_(state), rss0_(resident_bytes()) {}
  void start() {
    base_ = g_held.load();
    g_peak.store(base_);
  }
  void stop() {
    peak_ = std::max(peak_, g_peak.load() - base_);
    held_ = g_held.load() - base_;
  }
  void report(long long edges) {
    const auto e = static_cast<double>(edges);
    state_.counters["edges"] = e;
    state_.counters["peak_heap_per_edge"] = static_cast<double>(peak_) / e;
    state_.counters["held_heap_per_edge"] = static_cast<double>(held_) / e;
    state_.counters["maxrss_growth_per_edge"] = static_cast<double>(peak_resident_bytes() - rss0_) / e;
  }

 private:
  benchmark::State& state_;
  long long rss0_;
  long long base_ = 0, peak_ = 0, held_ = 0;
};

long long grid_edges(int side) { return 2LL * side * (side - 1); }

// The way of the past: a FactorGraph, then PairwiseModel::from (both alive at the peak).
void BM_GridMemoryFromFactorGraph(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  HeapMeter meter(state);
  for (auto _ : state) {
    meter.start();
    PairwiseModel* m = nullptr;
    {
      const FactorGraph g = bench::grid(side, side, kLabels, 3);
      m = new PairwiseModel(PairwiseModel::from(g));
    }
    meter.stop();
    state.PauseTiming();
    delete m;
    state.ResumeTiming();
  }
  meter.report(grid_edges(side));
}
BENCHMARK(BM_GridMemoryFromFactorGraph)->ArgName("side")->Arg(1000)->Iterations(1)->Unit(benchmark::kMillisecond);

// Straight into a new PairwiseModel with the builder.
void BM_GridMemoryBuilder(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  HeapMeter meter(state);
  for (auto _ : state) {
    meter.start();
    auto* m = new PairwiseModel;
    bench::grid_model(side, side, kLabels, 3, *m);
    meter.stop();
    state.PauseTiming();
    delete m;
    state.ResumeTiming();
  }
  meter.report(grid_edges(side));
}
BENCHMARK(BM_GridMemoryBuilder)->ArgName("side")->Arg(1000)->Iterations(1)->Unit(benchmark::kMillisecond);

// Rebuilding one PairwiseModel: after the first build the model allocates
// nothing (the 2 bytes per edge are grid_model's vector of cardinalities).
void BM_GridMemoryRebuild(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  PairwiseModel m;
  bench::grid_model(side, side, kLabels, 3, m);
  HeapMeter meter(state);
  for (auto _ : state) {
    meter.start();
    bench::grid_model(side, side, kLabels, 3, m);
    meter.stop();
  }
  meter.report(grid_edges(side));
}
BENCHMARK(BM_GridMemoryRebuild)->ArgName("side")->Arg(1000)->Iterations(2)->Unit(benchmark::kMillisecond);

// One solve on the built model: the heap the solver adds on top of the model.
// arg: 0 lbp (sum-product, sequential, 5 sweeps), 1 lbp MAP (max-product,
// 5 sweeps, decoding), 2 trw-s (3 iterations), 3 icm.
void BM_GridMemorySolve(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  PairwiseModel m;
  bench::grid_model(side, side, kLabels, 3, m);
  LoopyBp::Options bo;
  bo.tolerance = 0.0;
  bo.max_iterations = 5;
  const LoopyBp bp(bo);
  TrwS::Options to;
  to.max_iterations = 3;
  to.tolerance = 0.0;
  const TrwS trws(to);
  const Icm icm;
  HeapMeter meter(state);
  for (auto _ : state) {
    meter.start();
    switch (state.range(1)) {
      case 0: benchmark::DoNotOptimize(bp.solve_marginals(m).log_z); break;
      case 1: benchmark::DoNotOptimize(bp.solve_map(m).energy); break;
      case 2: benchmark::DoNotOptimize(trws.solve(m).energy); break;
      default: benchmark::DoNotOptimize(icm.solve(m).energy); break;
    }
    meter.stop();
  }
  meter.report(grid_edges(side));
}
BENCHMARK(BM_GridMemorySolve)
    ->ArgNames({"side", "method"})
    ->Args({1000, 0})
    ->Args({1000, 1})
    ->Args({1000, 2})
    ->Args({1000, 3})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
