#pragma once
// Seeded model builders shared by the pgm benchmarks (and mirrored by the
// peer-comparison drivers described in docs/pgm/benchmarks.md): random
// log-potentials N(0, 1) on every unary and pairwise entry.

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <span>
#include <utility>
#include <vector>

#include "pgm/factor_graph.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm::bench {

inline void add_random_unaries(FactorGraph& g, int labels, std::mt19937_64& rng) {
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int v = 0; v < g.num_variables(); ++v) {
    Eigen::ArrayXd u(labels);
    for (int a = 0; a < labels; ++a) u[a] = nd(rng);
    g.add_unary(v, u);
  }
}

inline void add_random_pairwise(FactorGraph& g, int i, int j, int labels, double scale, std::mt19937_64& rng) {
  std::normal_distribution<double> nd(0.0, scale);
  Eigen::MatrixXd p(labels, labels);
  for (int b = 0; b < labels; ++b) {
    for (int a = 0; a < labels; ++a) p(a, b) = nd(rng);
  }
  g.add_pairwise(i, j, p);
}

/// `edges` distinct random pairs over `n` variables (a connected spanning
/// chain first when edges >= n - 1, so the graph is connected).
inline FactorGraph random_graph(int n, int edges, int labels, std::uint64_t seed, double pair_scale = 1.0) {
  std::mt19937_64 rng(seed);
  FactorGraph g;
  g.add_variables(n, labels);
  add_random_unaries(g, labels, rng);
  std::set<std::pair<int, int>> used;
  std::vector<int> perm(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) perm[static_cast<std::size_t>(v)] = v;
  std::shuffle(perm.begin(), perm.end(), rng);
  for (int k = 1; k < n && static_cast<int>(used.size()) < edges; ++k) {
    const int a = perm[static_cast<std::size_t>(k - 1)];
    const int b = perm[static_cast<std::size_t>(k)];
    used.insert({std::min(a, b), std::max(a, b)});
    add_random_pairwise(g, a, b, labels, pair_scale, rng);
  }
  std::uniform_int_distribution<int> pick(0, n - 1);
  const long long max_edges = static_cast<long long>(n) * (n - 1) / 2;
  while (static_cast<int>(used.size()) < edges && static_cast<long long>(used.size()) < max_edges) {
    int a = pick(rng);
    int b = pick(rng);
    if (a == b) continue;
    if (!used.insert({std::min(a, b), std::max(a, b)}).second) continue;
    add_random_pairwise(g, a, b, labels, pair_scale, rng);
  }
  return g;
}

/// The scene-graph-sized CRF of the anchoring system: 20 objects, 9 classes,
/// 60 edges.
inline FactorGraph scene_graph_crf(std::uint64_t seed) { return random_graph(20, 60, 9, seed); }

/// A rows x cols 4-connected grid.
inline FactorGraph grid(int rows, int cols, int labels, std::uint64_t seed, double pair_scale = 1.0) {
  std::mt19937_64 rng(seed);
  FactorGraph g;
  g.add_variables(rows * cols, labels);
  add_random_unaries(g, labels, rng);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int v = r * cols + c;
      if (c + 1 < cols) add_random_pairwise(g, v, v + 1, labels, pair_scale, rng);
      if (r + 1 < rows) add_random_pairwise(g, v, v + cols, labels, pair_scale, rng);
    }
  }
  return g;
}

/// grid(rows, cols, labels, seed, pair_scale) built straight into `m` with the
/// PairwiseModel builder (no FactorGraph): the same random draws in the same
/// order, so the same model as PairwiseModel::from(grid(...)), bit for bit.
inline void grid_model(int rows, int cols, int labels, std::uint64_t seed, PairwiseModel& m, double pair_scale = 1.0) {
  std::mt19937_64 rng(seed);
  const std::vector<int> cardinalities(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), labels);
  m.reset(cardinalities);
  const std::int64_t edges = 2LL * rows * cols - rows - cols;
  m.reserve(edges, edges * labels * labels);
  std::normal_distribution<double> unary(0.0, 1.0);
  for (int v = 0; v < rows * cols; ++v) {
    for (double& x : m.mutable_unary(v)) x = unary(rng);
  }
  const auto fill = [&](std::span<double> t) {
    // A fresh distribution per table, as add_random_pairwise draws them.
    std::normal_distribution<double> nd(0.0, pair_scale);
    for (double& x : t) x = nd(rng);
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int v = r * cols + c;
      if (c + 1 < cols) fill(m.add_edge(v, v + 1));
      if (r + 1 < rows) fill(m.add_edge(v, v + cols));
    }
  }
  m.finalize();
}

}  // namespace pgm::bench
