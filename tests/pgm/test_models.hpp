#pragma once
// Families of tiny seeded models for the inference tests, and an exact
// enumerator independent of the library's solvers.

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "pgm/factor_graph.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm::test {

/// How the log-potentials of a model are drawn.
enum class Potentials {
  kRandom,  // independent N(0, scale^2) entries
  kPotts,   // unaries random, pairwise scale * coupling on the diagonal (attractive or repulsive)
};

struct ModelSpec {
  Potentials potentials = Potentials::kRandom;
  double scale = 1.0;
  /// Probability that a pairwise / higher-order entry is a hard zero (-inf);
  /// one entry per table is kept finite.
  double hard_zero_fraction = 0.0;
  int labels = 2;
  std::uint64_t seed = 1;
};

/// A named model for parameterised tests.
struct NamedModel {
  std::string name;
  FactorGraph graph;
  bool is_forest = false;  // the factor graph (with factors as nodes) has no cycle
  bool pairwise = true;
};

class ModelBuilder {
 public:
  explicit ModelBuilder(const ModelSpec& spec) : spec_(spec), rng_(spec.seed) {}

  FactorGraph graph_with(int n, const std::vector<std::pair<int, int>>& edges) {
    FactorGraph g;
    g.add_variables(n, spec_.labels);
    for (int v = 0; v < n; ++v) g.add_unary(v, random_table(spec_.labels, false));
    for (const auto& [i, j] : edges) g.add_factor({i, j}, pair_table());
    return g;
  }

  Eigen::ArrayXd random_table(std::size_t size, bool allow_zeros) {
    std::normal_distribution<double> nd(0.0, spec_.scale);
    std::uniform_real_distribution<double> ud(0.0, 1.0);
    Eigen::ArrayXd t(static_cast<Eigen::Index>(size));
    for (Eigen::Index k = 0; k < t.size(); ++k) t[k] = nd(rng_);
    if (allow_zeros && spec_.hard_zero_fraction > 0.0) {
      const auto keep = static_cast<Eigen::Index>(std::uniform_int_distribution<std::size_t>(0, size - 1)(rng_));
      for (Eigen::Index k = 0; k < t.size(); ++k) {
        if (k != keep && ud(rng_) < spec_.hard_zero_fraction) t[k] = -std::numeric_limits<double>::infinity();
      }
    }
    return t;
  }

  Eigen::ArrayXd pair_table() {
    const int k = spec_.labels;
    if (spec_.potentials == Potentials::kPotts) {
      std::normal_distribution<double> nd(0.0, spec_.scale);
      const double coupling = nd(rng_);
      Eigen::ArrayXd t = Eigen::ArrayXd::Zero(k * k);
      for (int a = 0; a < k; ++a) t[a + k * a] = coupling;
      if (spec_.hard_zero_fraction > 0.0) {
        std::uniform_real_distribution<double> ud(0.0, 1.0);
        for (int a = 0; a < k; ++a) {
          for (int b = 0; b < k; ++b) {
            if (a != b && ud(rng_) < spec_.hard_zero_fraction) t[a + k * b] = -std::numeric_limits<double>::infinity();
          }
        }
      }
      return t;
    }
    return random_table(static_cast<std::size_t>(k * k), true);
  }

  std::mt19937_64& rng() { return rng_; }

 private:
  ModelSpec spec_;
  std::mt19937_64 rng_;
};

inline FactorGraph chain(int n, const ModelSpec& s) {
  std::vector<std::pair<int, int>> e;
  for (int v = 0; v + 1 < n; ++v) e.emplace_back(v, v + 1);
  return ModelBuilder(s).graph_with(n, e);
}

inline FactorGraph star(int leaves, const ModelSpec& s) {
  std::vector<std::pair<int, int>> e;
  // Alternate the orientation so both table directions are exercised.
  for (int v = 1; v <= leaves; ++v) e.push_back(v % 2 ? std::make_pair(0, v) : std::make_pair(v, 0));
  return ModelBuilder(s).graph_with(leaves + 1, e);
}

inline FactorGraph random_tree(int n, const ModelSpec& s) {
  ModelBuilder b(s);
  std::vector<std::pair<int, int>> e;
  for (int v = 1; v < n; ++v) {
    const int parent = std::uniform_int_distribution<int>(0, v - 1)(b.rng());
    e.push_back(v % 3 ? std::make_pair(parent, v) : std::make_pair(v, parent));
  }
  return b.graph_with(n, e);
}

/// Several random trees side by side plus an isolated variable.
inline FactorGraph forest(int trees, int size, const ModelSpec& s) {
  ModelBuilder b(s);
  std::vector<std::pair<int, int>> e;
  for (int t = 0; t < trees; ++t) {
    const int base = t * size;
    for (int v = 1; v < size; ++v) {
      const int parent = std::uniform_int_distribution<int>(0, v - 1)(b.rng());
      e.emplace_back(base + parent, base + v);
    }
  }
  return b.graph_with(trees * size + 1, e);
}

inline FactorGraph grid(int rows, int cols, const ModelSpec& s) {
  std::vector<std::pair<int, int>> e;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int v = r * cols + c;
      if (c + 1 < cols) e.emplace_back(v, v + 1);
      if (r + 1 < rows) e.emplace_back(v, v + cols);
    }
  }
  return ModelBuilder(s).graph_with(rows * cols, e);
}

/// A rows x cols grid in pairwise form (4-neighbour edges, right and down),
/// every unary and table entry N(0, 1) from `seed`.
inline PairwiseModel pairwise_grid(int rows, int cols, int labels, std::uint64_t seed) {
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

inline FactorGraph complete(int n, const ModelSpec& s) {
  std::vector<std::pair<int, int>> e;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) e.emplace_back(i, j);
  }
  return ModelBuilder(s).graph_with(n, e);
}

/// Unaries plus factors of arity 3: a chain of triples sharing one variable
/// (a factor-graph tree) when `tree`, else overlapping triples with cycles.
inline FactorGraph higher_order(int n, bool tree, const ModelSpec& s) {
  ModelBuilder b(s);
  FactorGraph g;
  g.add_variables(n, s.labels);
  for (int v = 0; v < n; ++v) g.add_unary(v, b.random_table(static_cast<std::size_t>(s.labels), false));
  const auto t3 = static_cast<std::size_t>(s.labels * s.labels * s.labels);
  if (tree) {
    for (int v = 0; v + 2 < n; v += 2) g.add_factor({v + 1, v, v + 2}, b.random_table(t3, true));
  } else {
    for (int v = 0; v + 2 < n; ++v) g.add_factor({v, v + 1, v + 2}, b.random_table(t3, true));
    g.add_factor({n - 1, 0}, b.random_table(static_cast<std::size_t>(s.labels * s.labels), true));
  }
  return g;
}

/// Every model family in a few sizes, labels and potential types.
inline std::vector<NamedModel> model_zoo(bool with_hard_zeros) {
  std::vector<NamedModel> zoo;
  std::uint64_t seed = with_hard_zeros ? 1000 : 1;
  for (int labels : {2, 3}) {
    for (Potentials p : {Potentials::kRandom, Potentials::kPotts}) {
      ModelSpec s;
      s.labels = labels;
      s.potentials = p;
      s.hard_zero_fraction = with_hard_zeros ? 0.3 : 0.0;
      const std::string tag = std::string(p == Potentials::kPotts ? "potts" : "random") + "_k" +
                              std::to_string(labels) + (with_hard_zeros ? "_zeros" : "");
      auto add = [&](std::string name, FactorGraph g, bool forest_, bool pw) {
        zoo.push_back({name + "_" + tag, std::move(g), forest_, pw});
      };
      s.seed = ++seed;
      add("chain6", chain(6, s), true, true);
      s.seed = ++seed;
      add("star5", star(5, s), true, true);
      s.seed = ++seed;
      add("tree8", random_tree(8, s), true, true);
      s.seed = ++seed;
      add("forest", forest(2, 4, s), true, true);
      s.seed = ++seed;
      add("grid3x3", grid(3, 3, s), false, true);
      s.seed = ++seed;
      add("complete5", complete(5, s), false, true);
      s.seed = ++seed;
      add("triples_tree7", higher_order(7, true, s), true, false);
      s.seed = ++seed;
      add("triples_loop6", higher_order(6, false, s), false, false);
    }
  }
  return zoo;
}

/// Exact answers by enumerating every assignment (written independently of
/// pgm's solvers; only FactorGraph's tables are used).
struct Exact {
  std::vector<Eigen::ArrayXd> marginals;
  std::vector<Eigen::ArrayXd> factor_marginals;
  double log_z = 0.0;
  double min_energy = 0.0;
  std::vector<Assignment> minimisers;  // every assignment within 1e-9 of the minimum
};

inline double score_of(const FactorGraph& g, const Assignment& x) {
  double s = 0.0;
  for (const Factor& f : g.factors()) {
    std::size_t idx = 0;
    std::size_t stride = 1;
    for (std::size_t p = 0; p < f.scope().size(); ++p) {
      idx += stride * static_cast<std::size_t>(x[static_cast<std::size_t>(f.scope()[p])]);
      stride *= static_cast<std::size_t>(f.cardinalities()[p]);
    }
    s += f.log_table()[static_cast<Eigen::Index>(idx)];
  }
  return s;
}

inline Exact enumerate(const FactorGraph& g) {
  const int n = g.num_variables();
  Assignment x(static_cast<std::size_t>(n), 0);
  std::vector<std::pair<Assignment, double>> all;
  double mx = -std::numeric_limits<double>::infinity();
  while (true) {
    const double s = score_of(g, x);
    all.emplace_back(x, s);
    mx = std::max(mx, s);
    int v = 0;
    while (v < n && ++x[static_cast<std::size_t>(v)] == g.cardinality(v)) x[static_cast<std::size_t>(v++)] = 0;
    if (v == n) break;
  }
  Exact e;
  e.min_energy = -mx;
  double z = 0.0;
  for (const auto& [a, s] : all) z += std::exp(s - mx);
  e.log_z = mx + std::log(z);
  e.marginals.resize(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) e.marginals[static_cast<std::size_t>(v)] = Eigen::ArrayXd::Zero(g.cardinality(v));
  for (const Factor& f : g.factors())
    e.factor_marginals.push_back(Eigen::ArrayXd::Zero(static_cast<Eigen::Index>(f.size())));
  for (const auto& [a, s] : all) {
    const double p = std::exp(s - e.log_z);
    for (int v = 0; v < n; ++v) e.marginals[static_cast<std::size_t>(v)][a[static_cast<std::size_t>(v)]] += p;
    for (std::size_t fi = 0; fi < g.factors().size(); ++fi) {
      const Factor& f = g.factors()[fi];
      std::size_t idx = 0;
      std::size_t stride = 1;
      for (std::size_t q = 0; q < f.scope().size(); ++q) {
        idx += stride * static_cast<std::size_t>(a[static_cast<std::size_t>(f.scope()[q])]);
        stride *= static_cast<std::size_t>(f.cardinalities()[q]);
      }
      e.factor_marginals[fi][static_cast<Eigen::Index>(idx)] += p;
    }
    if (std::isfinite(s) && -s <= e.min_energy + 1e-9) e.minimisers.push_back(a);
  }
  return e;
}

}  // namespace pgm::test
