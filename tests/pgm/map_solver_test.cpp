// MapSolver::solve(const PairwiseModel&) against solve(const FactorGraph&)
// for every method of the registry: the pairwise paths solve the model
// without conversion, the others through to_factor_graph(), and all give the
// same result as on the equivalent factor graph.

#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pgm/methods.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm {
namespace {

// One unary factor per variable, then the edges: the layout of
// PairwiseModel::to_factor_graph(), so both entry points see the same graph.
// `attractive` makes every binary term submodular (for graph cut).
FactorGraph random_pairwise(int n, const std::vector<std::pair<int, int>>& edges, int max_labels, bool attractive,
                            std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_int_distribution<int> card(2, max_labels);
  FactorGraph g;
  for (int v = 0; v < n; ++v) g.add_variable(card(rng));
  for (int v = 0; v < n; ++v) {
    Eigen::ArrayXd u(g.cardinality(v));
    for (auto& x : u) x = nd(rng);
    g.add_unary(v, u);
  }
  for (const auto& [i, j] : edges) {
    Eigen::MatrixXd t(g.cardinality(i), g.cardinality(j));
    for (Eigen::Index b = 0; b < t.cols(); ++b) {
      for (Eigen::Index a = 0; a < t.rows(); ++a) t(a, b) = attractive ? (a == b ? std::abs(nd(rng)) : 0.0) : nd(rng);
    }
    g.add_pairwise(i, j, t);
  }
  return g;
}

std::vector<std::pair<int, int>> grid_edges(int rows, int cols) {
  std::vector<std::pair<int, int>> e;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (c + 1 < cols) e.emplace_back(r * cols + c, r * cols + c + 1);
      if (r + 1 < rows) e.emplace_back(r * cols + c + cols, r * cols + c);  // both orientations occur
    }
  }
  return e;
}

std::vector<std::pair<std::string, FactorGraph>> models() {
  std::vector<std::pair<std::string, FactorGraph>> m;
  m.emplace_back("grid 3x3, up to 3 labels", random_pairwise(9, grid_edges(3, 3), 3, false, 1));
  m.emplace_back("grid 3x3, binary", random_pairwise(9, grid_edges(3, 3), 2, false, 2));
  m.emplace_back("grid 3x4, binary attractive", random_pairwise(12, grid_edges(3, 4), 2, true, 3));
  m.emplace_back("chain, up to 4 labels", random_pairwise(6, {{0, 1}, {2, 1}, {2, 3}, {3, 4}, {5, 4}}, 4, false, 4));
  m.emplace_back("loops, attractive",
                 random_pairwise(7, {{0, 1}, {1, 2}, {2, 0}, {3, 4}, {4, 5}, {5, 6}, {6, 3}, {2, 3}}, 3, true, 5));
  return m;
}

std::vector<std::pair<std::string, MethodParams>> configs() {
  std::vector<std::pair<std::string, MethodParams>> c;
  for (Method m : all_methods()) {
    if (supports_map(m)) c.emplace_back(to_string(m), MethodParams{});
  }
  c.emplace_back("lbp", MethodParams{{"schedule", "residual"}});
  c.emplace_back("lbp", MethodParams{{"fast_path", "0"}});
  c.emplace_back("icm", MethodParams{{"order", "random"}, {"restarts", "2"}});
  return c;
}

TEST(MapSolver, SolvesAPairwiseModelAsItsFactorGraph) {
  for (const auto& [method, params] : configs()) {
    const auto solver = make_map_solver(parse_method(method), params);
    int solved = 0;
    for (const auto& [name, g] : models()) {
      SCOPED_TRACE(method + " " + std::to_string(params.size()) + " params on " + name);
      const PairwiseModel pm = PairwiseModel::from(g);
      MapResult a, b;
      bool threw_a = false, threw_b = false;
      try {
        a = solver->solve(g);
      } catch (const ModelError&) {
        threw_a = true;
      }
      try {
        b = solver->solve(pm);
      } catch (const ModelError&) {
        threw_b = true;
      }
      ASSERT_EQ(threw_a, threw_b);
      if (threw_a) continue;
      ++solved;
      EXPECT_EQ(a.assignment, b.assignment);
      EXPECT_DOUBLE_EQ(a.energy, b.energy);
      EXPECT_EQ(a.iterations, b.iterations);
      EXPECT_EQ(a.converged, b.converged);
      EXPECT_EQ(a.truncated_terms, b.truncated_terms);
      ASSERT_EQ(a.lower_bound.has_value(), b.lower_bound.has_value());
      if (a.lower_bound) {
        EXPECT_DOUBLE_EQ(*a.lower_bound, *b.lower_bound);
      }
    }
    EXPECT_GT(solved, 0) << method << " refused every model";
  }
}

}  // namespace
}  // namespace pgm
