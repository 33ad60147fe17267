// A solve given a workspace that has already served a model of the same size
// allocates nothing but its result: the heap allocations of the solve (counted
// by this program's malloc, which operator new and Eigen's arrays both go
// through) equal those of a copy of its result. A program of its own: the
// counting malloc replaces the C library's for the whole process (GNU C
// library only, and not under AddressSanitizer, which has a malloc of its own;
// elsewhere the tests are skipped).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "pgm/alpha_beta_swap.hpp"
#include "pgm/alpha_expansion.hpp"
#include "pgm/brute_force.hpp"
#include "pgm/factor_graph.hpp"
#include "pgm/gibbs.hpp"
#include "pgm/graph_cut.hpp"
#include "pgm/greedy_icm.hpp"
#include "pgm/icm.hpp"
#include "pgm/junction_tree.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/mean_field.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/trw_s.hpp"
#include "test_models.hpp"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PGM_TEST_ASAN 1
#endif
#endif
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(PGM_TEST_ASAN)
#define PGM_TEST_COUNTS_MALLOC 1
#endif

namespace {
// Counting is on only while a measured call runs (single-threaded test).
bool g_counting = false;
long g_allocations = 0;

[[maybe_unused]] void count() {
  if (g_counting) ++g_allocations;
}
}  // namespace

#ifdef PGM_TEST_COUNTS_MALLOC
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
}
#endif

namespace pgm {
namespace {

template <class F>
long allocations_of(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations;
}

struct Counts {
  long solve = 0;   // allocations of the second solve
  long result = 0;  // allocations of a copy of its result
};

// Solves `first` (to grow a workspace), then counts the allocations of solving
// `second` and those of copying its result.
template <class Solve>
Counts count_second_solve(const Solve& solve, const auto& first, const auto& second) {
  (void)solve(first);
  decltype(solve(second)) result;
  Counts c;
  c.solve = allocations_of([&] { result = solve(second); });
  std::vector<decltype(result)> copies;
  copies.reserve(1);
  c.result = allocations_of([&] { copies.push_back(result); });
  return c;
}

// `second` has the size of `first` and other content.
template <class Solve>
void expect_only_the_result_allocated(const Solve& solve, const auto& first, const auto& second) {
  const Counts c = count_second_solve(solve, first, second);
  EXPECT_GT(c.result, 0);
  EXPECT_EQ(c.solve, c.result);
}

class WorkspaceAllocation : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef PGM_TEST_COUNTS_MALLOC
    GTEST_SKIP() << "allocations are counted only with the GNU C library's malloc";
#endif
  }

  const PairwiseModel a_ = test::pairwise_grid(12, 10, 4, 1);
  const PairwiseModel b_ = test::pairwise_grid(12, 10, 4, 2);
  const PairwiseModel binary_a_ = test::pairwise_grid(12, 10, 2, 3);
  const PairwiseModel binary_b_ = test::pairwise_grid(12, 10, 2, 4);
  const FactorGraph ga_ = a_.to_factor_graph();
  const FactorGraph gb_ = b_.to_factor_graph();
  // Narrow enough for the exact methods (width 4; 4^8 joint states).
  const FactorGraph narrow_a_ = test::pairwise_grid(4, 10, 4, 5).to_factor_graph();
  const FactorGraph narrow_b_ = test::pairwise_grid(4, 10, 4, 6).to_factor_graph();
  const FactorGraph tiny_a_ = test::pairwise_grid(2, 4, 4, 7).to_factor_graph();
  const FactorGraph tiny_b_ = test::pairwise_grid(2, 4, 4, 8).to_factor_graph();
};

TEST_F(WorkspaceAllocation, OfLoopyBpIsOnlyTheResult) {
  for (BpSchedule s : {BpSchedule::kParallel, BpSchedule::kSequential, BpSchedule::kResidual}) {
    SCOPED_TRACE(to_string(s));
    LoopyBp::Options o;
    o.schedule = s;
    o.max_iterations = 20;
    const LoopyBp bp(o);
    LoopyBp::Workspace ws;
    expect_only_the_result_allocated([&](const PairwiseModel& m) { return bp.solve_marginals(m, ws); }, a_, b_);
    expect_only_the_result_allocated([&](const PairwiseModel& m) { return bp.solve_map(m, ws); }, a_, b_);
  }
}

TEST_F(WorkspaceAllocation, OfTrwSIsOnlyTheResult) {
  TrwS::Options o;
  o.max_iterations = 10;
  const TrwS trws(o);
  TrwS::Workspace ws;
  expect_only_the_result_allocated([&](const PairwiseModel& m) { return trws.solve(m, ws); }, a_, b_);
}

TEST_F(WorkspaceAllocation, OfIcmIsOnlyTheResult) {
  Icm::Options o;
  o.order = IcmOrder::kRandom;
  o.restarts = 2;
  for (const Icm& icm : {Icm(), Icm(o)}) {
    Icm::Workspace ws;
    expect_only_the_result_allocated([&](const PairwiseModel& m) { return icm.solve(m, ws); }, a_, b_);
  }
}

TEST_F(WorkspaceAllocation, OfGreedyIcmIsOnlyTheResult) {
  const GreedyIcm greedy;
  GreedyIcm::Workspace ws;
  expect_only_the_result_allocated([&](const PairwiseModel& m) { return greedy.solve(m, ws); }, a_, b_);
}

TEST_F(WorkspaceAllocation, OfGraphCutIsOnlyTheResult) {
  GraphCut::Options o;
  o.non_submodular = NonSubmodular::kTruncate;
  const GraphCut cut(o);
  GraphCut::Workspace ws;
  expect_only_the_result_allocated([&](const PairwiseModel& m) { return cut.run(m, ws); }, binary_a_, binary_b_);
}

TEST_F(WorkspaceAllocation, OfAlphaExpansionIsOnlyTheResult) {
  const AlphaExpansion expansion;
  AlphaExpansion::Workspace ws;
  expect_only_the_result_allocated([&](const PairwiseModel& m) { return expansion.run(m, ws); }, a_, b_);
}

TEST_F(WorkspaceAllocation, OfAlphaBetaSwapIsOnlyTheResult) {
  const AlphaBetaSwap swap;
  AlphaBetaSwap::Workspace ws;
  expect_only_the_result_allocated([&](const PairwiseModel& m) { return swap.run(m, ws); }, a_, b_);
}

TEST_F(WorkspaceAllocation, OfMeanFieldIsOnlyTheResult) {
  MeanField::Options o;
  o.max_iterations = 20;
  const MeanField mf(o);
  MeanField::Workspace ws;
  expect_only_the_result_allocated([&](const FactorGraph& g) { return mf.solve_map(g, ws); }, ga_, gb_);
  expect_only_the_result_allocated([&](const FactorGraph& g) { return mf.solve_marginals(g, ws); }, ga_, gb_);
}

TEST_F(WorkspaceAllocation, OfGibbsIsOnlyTheResult) {
  Gibbs::Options o;
  o.burn_in = 5;
  o.num_samples = 10;
  const Gibbs gibbs(o);
  Gibbs::Workspace ws;
  expect_only_the_result_allocated([&](const FactorGraph& g) { return gibbs.solve_map(g, ws); }, ga_, gb_);
  expect_only_the_result_allocated([&](const FactorGraph& g) { return gibbs.solve_marginals(g, ws); }, ga_, gb_);
}

TEST_F(WorkspaceAllocation, OfJunctionTreeIsOnlyTheResult) {
  for (bool factor_beliefs : {true, false}) {
    JunctionTree::Options o;
    o.factor_beliefs = factor_beliefs;
    const JunctionTree jt(o);
    JunctionTree::Workspace ws;
    expect_only_the_result_allocated([&](const FactorGraph& g) { return jt.solve_marginals(g, ws); }, narrow_a_,
                                     narrow_b_);
    expect_only_the_result_allocated([&](const FactorGraph& g) { return jt.solve_map(g, ws); }, narrow_a_, narrow_b_);
  }
}

// A graph of another structure builds its structure again, but its tables
// go in the storage the larger graph before left: fewer allocations than
// without a workspace, and the storage is not given back and mapped anew.
TEST_F(WorkspaceAllocation, OfJunctionTreeOnAnotherStructureKeepsTheTableStorage) {
  const JunctionTree jt;
  JunctionTree::Workspace ws;
  (void)jt.solve_marginals(narrow_a_, ws);
  const long reused = allocations_of([&] { (void)jt.solve_marginals(tiny_a_, ws); });
  const long fresh = allocations_of([&] { (void)jt.solve_marginals(tiny_a_); });
  EXPECT_LT(reused, fresh);
}

TEST_F(WorkspaceAllocation, OfBruteForceIsOnlyTheResult) {
  const BruteForce bf;
  BruteForce::Workspace ws;
  expect_only_the_result_allocated([&](const FactorGraph& g) { return bf.solve_marginals(g, ws); }, tiny_a_, tiny_b_);
  expect_only_the_result_allocated([&](const FactorGraph& g) { return bf.solve_map(g, ws); }, tiny_a_, tiny_b_);
}

// Through the interfaces, with the workspace in a slot.
TEST_F(WorkspaceAllocation, ThroughAWorkspaceSlotIsOnlyTheResult) {
  const JunctionTree jt;
  const MarginalSolver& solver = jt;
  WorkspaceSlot slot;
  expect_only_the_result_allocated([&](const FactorGraph& g) { return solver.solve_marginals_reusing(g, slot); },
                                   narrow_a_, narrow_b_);
}

// Through the interfaces from FactorGraphs: the slot keeps the flattened
// model and the solver's workspace, so a second graph of the same size
// allocates only the result.
TEST_F(WorkspaceAllocation, OfThePairwiseMethodsThroughASlotIsOnlyTheResult) {
  Icm::Options random_icm;
  random_icm.order = IcmOrder::kRandom;
  random_icm.restarts = 2;
  TrwS::Options trws_options;
  trws_options.max_iterations = 10;
  const Icm icm;
  const Icm icm_random(random_icm);
  const GreedyIcm greedy;
  const TrwS trws(trws_options);
  const AlphaExpansion expansion;
  const AlphaBetaSwap swap;
  for (const MapSolver* solver : std::vector<const MapSolver*>{&icm, &icm_random, &greedy, &trws, &expansion, &swap}) {
    SCOPED_TRACE(solver->name());
    WorkspaceSlot slot;
    expect_only_the_result_allocated([&](const FactorGraph& g) { return solver->solve_map_reusing(g, slot); }, ga_,
                                     gb_);
  }
  GraphCut::Options cut_options;
  cut_options.non_submodular = NonSubmodular::kTruncate;
  const GraphCut cut(cut_options);
  WorkspaceSlot cut_slot;
  expect_only_the_result_allocated([&](const FactorGraph& g) { return cut.solve_map_reusing(g, cut_slot); },
                                   binary_a_.to_factor_graph(), binary_b_.to_factor_graph());
}

TEST_F(WorkspaceAllocation, OfLoopyBpThroughASlotIsOnlyTheResult) {
  for (BpSchedule s : {BpSchedule::kParallel, BpSchedule::kSequential, BpSchedule::kResidual}) {
    SCOPED_TRACE(to_string(s));
    LoopyBp::Options o;
    o.schedule = s;
    o.max_iterations = 20;
    const LoopyBp bp(o);
    WorkspaceSlot slot;
    expect_only_the_result_allocated(
        [&](const FactorGraph& g) { return bp.as_marginal_solver().solve_marginals_reusing(g, slot); }, ga_, gb_);
    expect_only_the_result_allocated(
        [&](const FactorGraph& g) { return bp.as_map_solver().solve_map_reusing(g, slot); }, ga_, gb_);
  }
}

TEST_F(WorkspaceAllocation, OfMeanFieldAndGibbsThroughASlotIsOnlyTheResult) {
  MeanField::Options mo;
  mo.max_iterations = 20;
  const MeanField mf(mo);
  Gibbs::Options go;
  go.burn_in = 5;
  go.num_samples = 10;
  const Gibbs gibbs(go);
  for (const MapMarginalSolver* solver : std::vector<const MapMarginalSolver*>{&mf, &gibbs}) {
    SCOPED_TRACE(solver->name());
    WorkspaceSlot slot;
    expect_only_the_result_allocated(
        [&](const FactorGraph& g) { return solver->as_map_solver().solve_map_reusing(g, slot); }, ga_, gb_);
    expect_only_the_result_allocated(
        [&](const FactorGraph& g) { return solver->as_marginal_solver().solve_marginals_reusing(g, slot); }, ga_, gb_);
  }
}

// Without the slot, the same solve from a FactorGraph flattens it afresh.
TEST_F(WorkspaceAllocation, OfASolveFromAFactorGraphWithoutASlotIsMore) {
  const Icm icm;
  const Counts c = count_second_solve([&](const FactorGraph& g) { return icm.solve(g); }, ga_, gb_);
  EXPECT_GT(c.solve, c.result);
}

// The counter sees the buffers of a solve without a workspace.
TEST_F(WorkspaceAllocation, CountsTheBuffersOfASolveWithoutOne) {
  const GreedyIcm greedy;
  const Counts c = count_second_solve([&](const PairwiseModel& m) { return greedy.solve(m); }, a_, b_);
  EXPECT_GT(c.solve, c.result);
}

}  // namespace
}  // namespace pgm
