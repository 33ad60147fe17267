// Solving one model again and again in a plain loop, as a program that
// re-solves its model every frame does: the 100 x 100 grid with K = 5 labels
// of bench_models.hpp, flattened once, then one solve per benchmark
// iteration, each with buffers of its own (reuse:0, what solve(model) does)
// or with one workspace kept across the loop (reuse:1; LoopyBp::Workspace,
// TrwS::Workspace, Icm::Workspace).
// Both clocks are reported: Time is the wall clock, CPU the process CPU time
// (user + system). Counters per solve: sys_ms (system CPU time, getrusage
// ru_stime) and page_faults (ru_minflt), the cost of buffers that the C
// library hands back to the system after a solve and that the next solve has
// to map and zero again.
// Each case is a loop of 20 solves from the model's construction on, the
// first solves included. The C library adapts its thresholds to the sizes it
// sees freed, so what a loop costs depends on the heap's history: run each
// case in a process of its own (--benchmark_filter with one case), as a
// program's loop starts; run together, the later cases find a heap that
// earlier ones have already adapted.
// Methods: 0 loopy BP (sum-product, sequential, 10 sweeps), 1 loopy BP MAP
// (max-product, sequential, 10 sweeps, decoding), 2 TRW-S (10 iterations),
// 3 ICM (from the unary maximum).

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include "bench_models.hpp"
#include "pgm/icm.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/trw_s.hpp"

namespace {

using namespace pgm;

struct Usage {
  double sys_seconds = 0.0;
  long minor_faults = 0;
};

Usage usage() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return {static_cast<double>(u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_stime.tv_usec), u.ru_minflt};
}

void BM_RepeatedSolveGrid100(benchmark::State& state) {
  const int method = static_cast<int>(state.range(0));
  const bool reuse = state.range(1) != 0;
  const PairwiseModel m = PairwiseModel::from(bench::grid(100, 100, 5, 3));
  LoopyBp::Options bo;
  bo.schedule = BpSchedule::kSequential;
  bo.tolerance = 0.0;
  bo.max_iterations = 10;
  const LoopyBp bp(bo);
  TrwS::Options to;
  to.tolerance = 0.0;
  to.max_iterations = 10;
  const TrwS trws(to);
  const Icm icm;
  LoopyBp::Workspace bp_ws;
  TrwS::Workspace trws_ws;
  Icm::Workspace icm_ws;
  const auto solve = [&] {
    switch (method) {
      case 0:
        benchmark::DoNotOptimize(reuse ? bp.solve_marginals(m, bp_ws).log_z : bp.solve_marginals(m).log_z);
        break;
      case 1:
        benchmark::DoNotOptimize(reuse ? bp.solve_map(m, bp_ws).energy : bp.solve_map(m).energy);
        break;
      case 2:
        benchmark::DoNotOptimize(reuse ? trws.solve(m, trws_ws).energy : trws.solve(m).energy);
        break;
      default:
        benchmark::DoNotOptimize(reuse ? icm.solve(m, icm_ws).energy : icm.solve(m).energy);
        break;
    }
  };
  const Usage u0 = usage();
  for (auto _ : state) solve();
  const Usage u1 = usage();
  const auto n = static_cast<double>(state.iterations());
  state.counters["sys_ms"] = 1e3 * (u1.sys_seconds - u0.sys_seconds) / n;
  state.counters["page_faults"] = static_cast<double>(u1.minor_faults - u0.minor_faults) / n;
}
BENCHMARK(BM_RepeatedSolveGrid100)
    ->ArgNames({"method", "reuse"})
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);

}  // namespace
