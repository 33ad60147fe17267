// Solving one model again and again in a plain loop, as a program that
// re-solves its model every frame does: the 100 x 100 grid with K = 5 labels
// of bench_models.hpp (K = 2 for the graph cut), flattened once (and, for the
// methods that solve factor graphs, kept as a FactorGraph), then one solve
// per benchmark iteration, each with buffers of its own (reuse:0, what
// solve(model) does) or with one workspace kept across the loop (reuse:1; the
// solver's Workspace).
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
// 3 ICM (from the unary maximum), 4 greedy ICM, 5 graph cut (K = 2,
// truncating), 6 alpha-expansion and 7 alpha-beta swap (2 sweeps each),
// 8 mean field (10 sweeps, marginals), 9 Gibbs (10 sweeps, marginals).
// BM_RepeatedSolveScene: the same methods (graph cut on K = 2) on a
// scene-graph-sized model, 20 variables, K = 9, 60 random edges
// (bench::scene_graph_crf), 2000 solves per case.
// The exact methods, on models they can solve: BM_RepeatedSolveExactGrid,
// the junction tree (0 marginals, 1 MAP) on the 4 x 100 grid with K = 5
// (width 4, 1.2e6 clique states, 10 MB of tables) and brute force (2
// marginals, 3 MAP) on the 3 x 4 grid with K = 3 (531441 joint states), 20
// solves per case; BM_RepeatedSolveExactScene, the junction tree on a
// scene-graph-sized model of 20 variables, K = 4, 30 random edges, and brute
// force on 8 variables, K = 4, 12 edges (65536 joint states), 200 solves per
// case.
// From FactorGraphs through the MapSolver / MarginalSolver interfaces, as
// CrfPredictor::predict and evaluate_methods solve a dataset's graphs: each
// solve with solve(graph) (reuse:0: the graph flattened and the buffers
// allocated afresh) or with solve_*_reusing(graph, slot) and one
// WorkspaceSlot kept across the loop (reuse:1: the flattened model and the
// buffers refilled in place). Methods: 0 ICM, 1 loopy BP MAP, 2 loopy BP
// sum-product (as above), 3 TRW-S (10 iterations).
// BM_RepeatedSolveSceneGraphs: ten scene-graph-sized graphs (20 variables,
// K = 9, 60 random edges, seeds 1 to 10) in turn, 2000 solves per case;
// BM_RepeatedSolveGraphGrid100: the 100 x 100 grid with K = 5 as a
// FactorGraph, 20 solves per case.

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdint>
#include <vector>

#include "bench_models.hpp"
#include "pgm/alpha_beta_swap.hpp"
#include "pgm/alpha_expansion.hpp"
#include "pgm/brute_force.hpp"
#include "pgm/gibbs.hpp"
#include "pgm/graph_cut.hpp"
#include "pgm/greedy_icm.hpp"
#include "pgm/icm.hpp"
#include "pgm/junction_tree.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/mean_field.hpp"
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

LoopyBp::Options bp_options() {
  LoopyBp::Options o;
  o.schedule = BpSchedule::kSequential;
  o.tolerance = 0.0;
  o.max_iterations = 10;
  return o;
}

TrwS::Options trws_options() {
  TrwS::Options o;
  o.tolerance = 0.0;
  o.max_iterations = 10;
  return o;
}

GraphCut::Options cut_options() {
  GraphCut::Options o;
  o.non_submodular = NonSubmodular::kTruncate;
  return o;
}

MoveMakingOptions move_options() {
  MoveMakingOptions o;
  o.max_sweeps = 2;
  return o;
}

MeanField::Options mean_field_options() {
  MeanField::Options o;
  o.tolerance = 0.0;
  o.max_iterations = 10;
  return o;
}

Gibbs::Options gibbs_options() {
  Gibbs::Options o;
  o.burn_in = 0;
  o.num_samples = 10;
  return o;
}

// The solvers of the methods above with one workspace each.
struct Solvers {
  const LoopyBp bp{bp_options()};
  const TrwS trws{trws_options()};
  const Icm icm;
  const GreedyIcm greedy;
  const GraphCut cut{cut_options()};
  const AlphaExpansion expansion{move_options()};
  const AlphaBetaSwap swap{move_options()};
  const MeanField mean_field{mean_field_options()};
  const Gibbs gibbs{gibbs_options()};
  LoopyBp::Workspace bp_ws;
  TrwS::Workspace trws_ws;
  Icm::Workspace icm_ws;
  GreedyIcm::Workspace greedy_ws;
  GraphCut::Workspace cut_ws;
  MoveMakingSolver::Workspace move_ws;
  MeanField::Workspace mean_field_ws;
  Gibbs::Workspace gibbs_ws;

  // `m` and `g` are the model as PairwiseModel and FactorGraph, `binary` the
  // model of the graph cut.
  void solve(int method, bool reuse, const PairwiseModel& m, const FactorGraph& g, const PairwiseModel& binary) {
    switch (method) {
      case 0: benchmark::DoNotOptimize(reuse ? bp.solve_marginals(m, bp_ws).log_z : bp.solve_marginals(m).log_z); break;
      case 1: benchmark::DoNotOptimize(reuse ? bp.solve_map(m, bp_ws).energy : bp.solve_map(m).energy); break;
      case 2: benchmark::DoNotOptimize(reuse ? trws.solve(m, trws_ws).energy : trws.solve(m).energy); break;
      case 3: benchmark::DoNotOptimize(reuse ? icm.solve(m, icm_ws).energy : icm.solve(m).energy); break;
      case 4: benchmark::DoNotOptimize(reuse ? greedy.solve(m, greedy_ws).energy : greedy.solve(m).energy); break;
      case 5: benchmark::DoNotOptimize(reuse ? cut.solve(binary, cut_ws).energy : cut.solve(binary).energy); break;
      case 6: benchmark::DoNotOptimize(reuse ? expansion.solve(m, move_ws).energy : expansion.solve(m).energy); break;
      case 7: benchmark::DoNotOptimize(reuse ? swap.solve(m, move_ws).energy : swap.solve(m).energy); break;
      case 8:
        benchmark::DoNotOptimize(reuse ? mean_field.solve_marginals(g, mean_field_ws).log_z
                                       : mean_field.solve_marginals(g).log_z);
        break;
      default:
        benchmark::DoNotOptimize(reuse ? gibbs.solve_marginals(g, gibbs_ws).iterations
                                       : gibbs.solve_marginals(g).iterations);
        break;
    }
  }
};

void run_loop(benchmark::State& state, const PairwiseModel& m, const FactorGraph& g, const PairwiseModel& binary) {
  const int method = static_cast<int>(state.range(0));
  const bool reuse = state.range(1) != 0;
  Solvers solvers;
  const Usage u0 = usage();
  for (auto _ : state) solvers.solve(method, reuse, m, g, binary);
  const Usage u1 = usage();
  const auto n = static_cast<double>(state.iterations());
  state.counters["sys_ms"] = 1e3 * (u1.sys_seconds - u0.sys_seconds) / n;
  state.counters["page_faults"] = static_cast<double>(u1.minor_faults - u0.minor_faults) / n;
}

void BM_RepeatedSolveGrid100(benchmark::State& state) {
  const FactorGraph g = bench::grid(100, 100, 5, 3);
  const PairwiseModel m = PairwiseModel::from(g);
  const PairwiseModel binary = PairwiseModel::from(bench::grid(100, 100, 2, 3));
  run_loop(state, m, g, binary);
}
BENCHMARK(BM_RepeatedSolveGrid100)
    ->ArgNames({"method", "reuse"})
    ->ArgsProduct({{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {0, 1}})
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);

void BM_RepeatedSolveScene(benchmark::State& state) {
  const FactorGraph g = bench::scene_graph_crf(5);
  const PairwiseModel m = PairwiseModel::from(g);
  const PairwiseModel binary = PairwiseModel::from(bench::random_graph(20, 60, 2, 5));
  run_loop(state, m, g, binary);
}
BENCHMARK(BM_RepeatedSolveScene)
    ->ArgNames({"method", "reuse"})
    ->ArgsProduct({{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {0, 1}})
    ->Iterations(2000)
    ->Unit(benchmark::kMicrosecond);

// Solves through the interfaces from FactorGraphs, with or without a slot.
void run_graph_loop(benchmark::State& state, const std::vector<FactorGraph>& graphs) {
  const int method = static_cast<int>(state.range(0));
  const bool reuse = state.range(1) != 0;
  const Icm icm;
  const LoopyBp bp(bp_options());
  const TrwS trws(trws_options());
  const MapSolver& map = method == 0   ? static_cast<const MapSolver&>(icm)
                         : method == 3 ? static_cast<const MapSolver&>(trws)
                                       : bp.as_map_solver();
  const MarginalSolver& marginals = bp.as_marginal_solver();
  WorkspaceSlot slot;
  std::size_t next = 0;
  const Usage u0 = usage();
  for (auto _ : state) {
    const FactorGraph& g = graphs[next];
    next = next + 1 == graphs.size() ? 0 : next + 1;
    if (method == 2) {
      benchmark::DoNotOptimize(reuse ? marginals.solve_marginals_reusing(g, slot).log_z : marginals.solve(g).log_z);
    } else {
      benchmark::DoNotOptimize(reuse ? map.solve_map_reusing(g, slot).energy : map.solve(g).energy);
    }
  }
  const Usage u1 = usage();
  const auto n = static_cast<double>(state.iterations());
  state.counters["sys_ms"] = 1e3 * (u1.sys_seconds - u0.sys_seconds) / n;
  state.counters["page_faults"] = static_cast<double>(u1.minor_faults - u0.minor_faults) / n;
}

void BM_RepeatedSolveSceneGraphs(benchmark::State& state) {
  std::vector<FactorGraph> graphs;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) graphs.push_back(bench::scene_graph_crf(seed));
  run_graph_loop(state, graphs);
}
BENCHMARK(BM_RepeatedSolveSceneGraphs)
    ->ArgNames({"method", "reuse"})
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->Iterations(2000)
    ->Unit(benchmark::kMicrosecond);

void BM_RepeatedSolveGraphGrid100(benchmark::State& state) {
  const std::vector<FactorGraph> graphs{bench::grid(100, 100, 5, 3)};
  run_graph_loop(state, graphs);
}
BENCHMARK(BM_RepeatedSolveGraphGrid100)
    ->ArgNames({"method", "reuse"})
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);

// The exact methods with one workspace each: `tree` is the junction tree's
// model, `small` brute force's.
struct ExactSolvers {
  const JunctionTree jt;
  const BruteForce bf;
  JunctionTree::Workspace jt_ws;
  BruteForce::Workspace bf_ws;

  void solve(int method, bool reuse, const FactorGraph& tree, const FactorGraph& small) {
    switch (method) {
      case 0:
        benchmark::DoNotOptimize(reuse ? jt.solve_marginals(tree, jt_ws).log_z : jt.solve_marginals(tree).log_z);
        break;
      case 1: benchmark::DoNotOptimize(reuse ? jt.solve_map(tree, jt_ws).energy : jt.solve_map(tree).energy); break;
      case 2:
        benchmark::DoNotOptimize(reuse ? bf.solve_marginals(small, bf_ws).log_z : bf.solve_marginals(small).log_z);
        break;
      default: benchmark::DoNotOptimize(reuse ? bf.solve_map(small, bf_ws).energy : bf.solve_map(small).energy); break;
    }
  }
};

void run_exact_loop(benchmark::State& state, const FactorGraph& tree, const FactorGraph& small) {
  const int method = static_cast<int>(state.range(0));
  const bool reuse = state.range(1) != 0;
  ExactSolvers solvers;
  const Usage u0 = usage();
  for (auto _ : state) solvers.solve(method, reuse, tree, small);
  const Usage u1 = usage();
  const auto n = static_cast<double>(state.iterations());
  state.counters["sys_ms"] = 1e3 * (u1.sys_seconds - u0.sys_seconds) / n;
  state.counters["page_faults"] = static_cast<double>(u1.minor_faults - u0.minor_faults) / n;
}

void BM_RepeatedSolveExactGrid(benchmark::State& state) {
  run_exact_loop(state, bench::grid(4, 100, 5, 3), bench::grid(3, 4, 3, 3));
}
BENCHMARK(BM_RepeatedSolveExactGrid)
    ->ArgNames({"method", "reuse"})
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);

void BM_RepeatedSolveExactScene(benchmark::State& state) {
  run_exact_loop(state, bench::random_graph(20, 30, 4, 5), bench::random_graph(8, 12, 4, 5));
}
BENCHMARK(BM_RepeatedSolveExactScene)
    ->ArgNames({"method", "reuse"})
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->Iterations(200)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
