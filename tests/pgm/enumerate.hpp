#pragma once
// Exact answers by enumerating every joint assignment of a tiny factor graph,
// and the small random model families the tests of the extra inference
// methods (TRW-S, graph cuts, Gibbs, mean field) run on. Independent of every
// solver of the library.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "pgm/factor_graph.hpp"

namespace pgm::testing {

struct Enumeration {
  double min_energy = std::numeric_limits<double>::infinity();
  Assignment argmin;
  double log_z = -std::numeric_limits<double>::infinity();
  std::vector<Eigen::ArrayXd> marginals;  // exact variable marginals
};

/// Calls f(assignment) for every joint assignment.
template <class F>
void for_each_assignment(const FactorGraph& g, F&& f) {
  Assignment a(static_cast<std::size_t>(g.num_variables()), 0);
  while (true) {
    f(a);
    int v = 0;
    for (; v < g.num_variables(); ++v) {
      auto& x = a[static_cast<std::size_t>(v)];
      if (++x < g.cardinality(v)) break;
      x = 0;
    }
    if (v == g.num_variables()) return;
  }
}

/// Log-score of `a` computed here from the factor tables (first scope
/// variable fastest, as documented in factor_graph.hpp), so that the exact
/// reference does not rest on FactorGraph::log_score, which the solvers use.
inline double independent_log_score(const FactorGraph& g, const Assignment& a) {
  double s = 0.0;
  for (const Factor& f : g.factors()) {
    std::size_t index = 0;
    std::size_t stride = 1;
    for (std::size_t p = 0; p < f.scope().size(); ++p) {
      index += stride * static_cast<std::size_t>(a[static_cast<std::size_t>(f.scope()[p])]);
      stride *= static_cast<std::size_t>(f.cardinalities()[p]);
    }
    s += f.log_table()[static_cast<Eigen::Index>(index)];
  }
  return s;
}

inline Enumeration enumerate(const FactorGraph& g) {
  Enumeration r;
  double mx = -std::numeric_limits<double>::infinity();
  for_each_assignment(g, [&](const Assignment& a) {
    const double s = independent_log_score(g, a);
    mx = std::max(mx, s);
    if (-s < r.min_energy) {
      r.min_energy = -s;
      r.argmin = a;
    }
  });
  r.marginals.resize(static_cast<std::size_t>(g.num_variables()));
  for (int v = 0; v < g.num_variables(); ++v) {
    r.marginals[static_cast<std::size_t>(v)] = Eigen::ArrayXd::Zero(g.cardinality(v));
  }
  if (r.argmin.empty()) r.argmin.assign(static_cast<std::size_t>(g.num_variables()), 0);
  if (mx == -std::numeric_limits<double>::infinity()) return r;  // Z = 0
  double z = 0.0;
  for_each_assignment(g, [&](const Assignment& a) {
    const double w = std::exp(independent_log_score(g, a) - mx);
    z += w;
    for (int v = 0; v < g.num_variables(); ++v) {
      r.marginals[static_cast<std::size_t>(v)][a[static_cast<std::size_t>(v)]] += w;
    }
  });
  for (auto& m : r.marginals) m /= z;
  r.log_z = mx + std::log(z);
  return r;
}

/// Edges of small graph families on n variables.
using EdgeList = std::vector<std::pair<int, int>>;
inline EdgeList chain_edges(int n) {
  EdgeList e;
  for (int i = 0; i + 1 < n; ++i) e.emplace_back(i, i + 1);
  return e;
}
inline EdgeList star_edges(int n) {
  EdgeList e;
  for (int i = 1; i < n; ++i) e.emplace_back(0, i);
  return e;
}
/// A random tree: each node i > 0 hangs below a random earlier node.
inline EdgeList random_tree_edges(int n, std::mt19937& rng) {
  EdgeList e;
  for (int i = 1; i < n; ++i) e.emplace_back(std::uniform_int_distribution<int>(0, i - 1)(rng), i);
  return e;
}
inline EdgeList grid_edges(int rows, int cols) {
  EdgeList e;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int v = r * cols + c;
      if (c + 1 < cols) e.emplace_back(v, v + 1);
      if (r + 1 < rows) e.emplace_back(v, v + cols);
    }
  }
  return e;
}
inline EdgeList complete_edges(int n) {
  EdgeList e;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) e.emplace_back(i, j);
  }
  return e;
}

/// Random unaries and fully random pairwise tables (log-potentials uniform in
/// [-scale, scale]).
inline FactorGraph random_pairwise(int n, int k, const EdgeList& edges, double scale, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-scale, scale);
  FactorGraph g;
  g.add_variables(n, k);
  for (int v = 0; v < n; ++v) {
    Eigen::ArrayXd t(k);
    for (int a = 0; a < k; ++a) t[a] = u(rng);
    g.add_unary(v, t);
  }
  for (const auto& [i, j] : edges) {
    Eigen::MatrixXd t(k, k);
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b < k; ++b) t(a, b) = u(rng);
    }
    g.add_pairwise(i, j, t);
  }
  return g;
}

/// Random unaries and Potts pairwise terms: energy w_ij >= 0 when the labels
/// differ, 0 when equal (w uniform in [0, max_weight]).
inline FactorGraph random_potts(int n, int k, const EdgeList& edges, double unary_scale, double max_weight,
                                std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-unary_scale, unary_scale);
  std::uniform_real_distribution<double> w(0.0, max_weight);
  FactorGraph g;
  g.add_variables(n, k);
  for (int v = 0; v < n; ++v) {
    Eigen::ArrayXd t(k);
    for (int a = 0; a < k; ++a) t[a] = u(rng);
    g.add_unary(v, t);
  }
  for (const auto& [i, j] : edges) {
    const double wij = w(rng);
    Eigen::MatrixXd t = Eigen::MatrixXd::Constant(k, k, -wij);
    t.diagonal().setZero();
    g.add_pairwise(i, j, t);
  }
  return g;
}

/// Energy split of `a` into its unary and pairwise parts (pairwise model).
inline std::pair<double, double> unary_and_pairwise_energy(const FactorGraph& g, const Assignment& a) {
  double eu = 0.0;
  double ep = 0.0;
  for (const Factor& f : g.factors()) {
    std::size_t index = 0;
    std::size_t stride = 1;
    for (std::size_t p = 0; p < f.scope().size(); ++p) {
      index += stride * static_cast<std::size_t>(a[static_cast<std::size_t>(f.scope()[p])]);
      stride *= static_cast<std::size_t>(f.cardinalities()[p]);
    }
    const double e = -f.log_table()[static_cast<Eigen::Index>(index)];
    (f.arity() <= 1 ? eu : ep) += e;
  }
  return {eu, ep};
}

}  // namespace pgm::testing
