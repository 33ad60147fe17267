// Solves with a reused workspace (LoopyBp, TrwS, Icm) give exactly what
// solves without one give, over a run of models of different sizes, label
// counts and zero potentials, and with different options on one workspace.

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pgm/icm.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/trw_s.hpp"

namespace pgm {
namespace {

// A random pairwise model: `n` variables of 1 to max_labels labels, random
// edges, a share of zero potentials.
PairwiseModel random_model(int n, int edges, int max_labels, double zero_share, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> card(1, max_labels);
  std::uniform_int_distribution<int> var(0, n - 1);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  std::vector<int> k(static_cast<std::size_t>(n));
  for (int& x : k) x = card(rng);
  PairwiseModel m;
  m.reset(k);
  for (int v = 0; v < n; ++v) {
    for (double& x : m.mutable_unary(v)) x = nd(rng);
  }
  for (int e = 0; e < edges; ++e) {
    const int i = var(rng);
    const int j = var(rng);
    if (i == j) continue;
    const auto t = m.add_edge(i, j);
    for (double& x : t) x = ud(rng) < zero_share ? -std::numeric_limits<double>::infinity() : nd(rng);
    t[0] = 0.0;  // every table keeps one non-zero entry
  }
  m.finalize();
  return m;
}

PairwiseModel grid_model(int rows, int cols, int labels, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  PairwiseModel m;
  m.reset(std::vector<int>(static_cast<std::size_t>(rows * cols), labels));
  for (int v = 0; v < rows * cols; ++v) {
    for (double& x : m.mutable_unary(v)) x = nd(rng);
  }
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int v = r * cols + c;
      if (c + 1 < cols) {
        for (double& x : m.add_edge(v, v + 1)) x = nd(rng);
      }
      if (r + 1 < rows) {
        for (double& x : m.add_edge(v + cols, v)) x = nd(rng);
      }
    }
  }
  m.finalize();
  return m;
}

// Large, small, zeros, larger again, the first again.
std::vector<PairwiseModel> model_run() {
  std::vector<PairwiseModel> r;
  r.push_back(grid_model(8, 9, 3, 1));
  r.push_back(random_model(5, 6, 4, 0.0, 2));
  r.push_back(random_model(30, 70, 4, 0.2, 3));
  r.push_back(grid_model(12, 12, 2, 4));
  r.push_back(grid_model(8, 9, 3, 1));
  return r;
}

void expect_same(const MapResult& a, const MapResult& b) {
  EXPECT_EQ(a.assignment, b.assignment);
  EXPECT_EQ(a.energy, b.energy);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.last_change, b.last_change);
  EXPECT_EQ(a.lower_bound, b.lower_bound);
}

void expect_same(const MarginalResult& a, const MarginalResult& b) {
  ASSERT_EQ(a.variable_beliefs.size(), b.variable_beliefs.size());
  for (std::size_t v = 0; v < a.variable_beliefs.size(); ++v) {
    EXPECT_TRUE((a.variable_beliefs[v] == b.variable_beliefs[v]).all()) << "variable " << v;
  }
  ASSERT_EQ(a.factor_beliefs.size(), b.factor_beliefs.size());
  for (std::size_t f = 0; f < a.factor_beliefs.size(); ++f) {
    EXPECT_TRUE((a.factor_beliefs[f] == b.factor_beliefs[f]).all()) << "edge " << f;
  }
  EXPECT_EQ(a.log_z, b.log_z);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.last_change, b.last_change);
}

std::vector<LoopyBp::Options> bp_options() {
  std::vector<LoopyBp::Options> r;
  for (BpSchedule s : {BpSchedule::kParallel, BpSchedule::kSequential, BpSchedule::kResidual}) {
    LoopyBp::Options o;
    o.schedule = s;
    o.max_iterations = 40;
    r.push_back(o);
    o.damping = 0.3;
    o.semiring = BpSemiring::kMaxProduct;
    r.push_back(o);
  }
  return r;
}

TEST(LoopyBpWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  const auto models = model_run();
  LoopyBp::Workspace ws;
  for (const LoopyBp::Options& o : bp_options()) {
    const LoopyBp bp(o);
    for (std::size_t k = 0; k < models.size(); ++k) {
      SCOPED_TRACE("schedule " + to_string(o.schedule) + ", model " + std::to_string(k));
      expect_same(bp.solve_marginals(models[k], ws), bp.solve_marginals(models[k]));
      expect_same(bp.solve_map(models[k], ws), bp.solve_map(models[k]));
    }
  }
  // A workspace moves.
  LoopyBp::Workspace moved = std::move(ws);
  const LoopyBp bp;
  expect_same(bp.solve_map(models[0], moved), bp.solve_map(models[0]));
}

TEST(TrwSWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  const auto models = model_run();
  TrwS::Workspace ws;
  for (int iterations : {3, 50}) {
    TrwS::Options o;
    o.max_iterations = iterations;
    const TrwS trws(o);
    for (std::size_t k = 0; k < models.size(); ++k) {
      SCOPED_TRACE("model " + std::to_string(k));
      expect_same(trws.solve(models[k], ws), trws.solve(models[k]));
    }
  }
}

TEST(IcmWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  const auto models = model_run();
  Icm::Workspace ws;
  std::vector<Icm::Options> options(3);
  options[1].order = IcmOrder::kRandom;
  options[1].restarts = 3;
  options[1].seed = 5;
  options[2].start = IcmStart::kRandom;
  options[2].max_sweeps = 2;
  for (const Icm::Options& o : options) {
    const Icm icm(o);
    for (std::size_t k = 0; k < models.size(); ++k) {
      SCOPED_TRACE("model " + std::to_string(k));
      expect_same(icm.solve(models[k], ws), icm.solve(models[k]));
    }
  }
  // More variables than the stack buffers hold.
  const PairwiseModel big = grid_model(20, 20, 70, 9);
  expect_same(Icm().solve(big, ws), Icm().solve(big));
}

}  // namespace
}  // namespace pgm
