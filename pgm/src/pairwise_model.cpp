#include "pgm/pairwise_model.hpp"

#include <algorithm>
#include <string>
#include <unordered_map>

namespace pgm {

namespace {

// "factor 17 (variables 3, 4, 5) has arity 3".
std::string describe_factor(const FactorGraph& graph, int f) {
  const Factor& fac = graph.factor(f);
  std::string vars;
  for (std::size_t q = 0; q < fac.scope().size() && q < 8; ++q) {
    vars += (q ? ", " : "") + std::to_string(fac.scope()[q]);
  }
  if (fac.scope().size() > 8) vars += ", ...";
  return "factor " + std::to_string(f) + " (variables " + vars + ") has arity " + std::to_string(fac.arity());
}

}  // namespace

PairwiseModel PairwiseModel::from(const FactorGraph& graph, std::string_view method) {
  if (!graph.is_pairwise()) {
    for (int f = 0; f < graph.num_factors(); ++f) {
      if (graph.factor(f).arity() > 2) {
        throw ModelError(std::string(method) + " takes only factors of one or two variables; " +
                         describe_factor(graph, f) +
                         " (junction-tree, brute-force, lbp, icm, greedy-icm, gibbs and mean-field take any factor graph)");
      }
    }
  }
  return from(graph);
}

PairwiseModel PairwiseModel::from(const FactorGraph& graph) {
  PairwiseModel m;
  const int n = graph.num_variables();
  m.cardinality_ = graph.cardinalities();
  m.max_cardinality_ = graph.max_cardinality();
  m.unary_offset_.resize(static_cast<std::size_t>(n) + 1);
  std::int64_t off = 0;
  for (int v = 0; v < n; ++v) {
    m.unary_offset_[static_cast<std::size_t>(v)] = off;
    off += graph.cardinality(v);
  }
  m.unary_offset_[static_cast<std::size_t>(n)] = off;
  m.unary_.assign(static_cast<std::size_t>(off), 0.0);

  // Key of an unordered pair, for merging parallel pairwise factors.
  std::unordered_map<std::uint64_t, int> edge_of_pair;
  auto key = [](VarIndex a, VarIndex b) {
    const auto lo = static_cast<std::uint64_t>(std::min(a, b));
    const auto hi = static_cast<std::uint64_t>(std::max(a, b));
    return (lo << 32) | hi;
  };

  for (int fi = 0; fi < graph.num_factors(); ++fi) {
    const Factor& f = graph.factor(fi);
    const auto& t = f.log_table();
    switch (f.arity()) {
      case 0:
        m.constant_ += t[0];
        break;
      case 1: {
        const VarIndex v = f.scope()[0];
        double* u = m.unary_.data() + m.unary_offset_[static_cast<std::size_t>(v)];
        for (Eigen::Index a = 0; a < t.size(); ++a) u[a] += t[a];
        break;
      }
      case 2: {
        const VarIndex i = f.scope()[0];
        const VarIndex j = f.scope()[1];
        const int ki = graph.cardinality(i);
        const int kj = graph.cardinality(j);
        auto [it, inserted] = edge_of_pair.try_emplace(key(i, j), static_cast<int>(m.edges_.size()));
        if (inserted) {
          m.edges_.push_back({i, j, static_cast<std::int64_t>(m.pairwise_.size())});
          m.pairwise_.insert(m.pairwise_.end(), t.data(), t.data() + t.size());
        } else {
          const Edge& e = m.edges_[static_cast<std::size_t>(it->second)];
          double* dst = m.pairwise_.data() + e.offset;
          const bool same = (e.i == i);
          for (int b = 0; b < kj; ++b) {
            for (int a = 0; a < ki; ++a) {
              const double x = t[a + static_cast<Eigen::Index>(ki) * b];
              if (same) {
                dst[a + ki * b] += x;
              } else {
                dst[b + kj * a] += x;
              }
            }
          }
        }
        break;
      }
      default:
        throw ModelError("the pairwise view needs factors of one or two variables; " + describe_factor(graph, fi));
    }
  }

  // CSR incidence lists.
  std::vector<std::int64_t> degree(static_cast<std::size_t>(n) + 1, 0);
  for (const Edge& e : m.edges_) {
    ++degree[static_cast<std::size_t>(e.i) + 1];
    ++degree[static_cast<std::size_t>(e.j) + 1];
  }
  for (int v = 0; v < n; ++v) degree[static_cast<std::size_t>(v) + 1] += degree[static_cast<std::size_t>(v)];
  m.adj_offset_ = degree;
  m.adj_.resize(static_cast<std::size_t>(degree[static_cast<std::size_t>(n)]));
  std::vector<std::int64_t> fill(degree.begin(), degree.end() - 1);
  // Oriented tables: edge e's table as stored (from e.i) at 2 * offset, its
  // transpose (from e.j) right after it.
  m.oriented_.resize(2 * m.pairwise_.size());
  for (int k = 0; k < static_cast<int>(m.edges_.size()); ++k) {
    const Edge& e = m.edges_[static_cast<std::size_t>(k)];
    const int ki = m.cardinality(e.i);
    const int kj = m.cardinality(e.j);
    const std::int64_t from_i = 2 * e.offset;
    const std::int64_t from_j = from_i + static_cast<std::int64_t>(ki) * kj;
    const double* t = m.pairwise_.data() + e.offset;
    std::copy_n(t, static_cast<std::size_t>(ki) * static_cast<std::size_t>(kj), m.oriented_.data() + from_i);
    double* tt = m.oriented_.data() + from_j;
    for (int b = 0; b < kj; ++b) {
      for (int a = 0; a < ki; ++a) tt[b + kj * a] = t[a + ki * b];
    }
    m.adj_[static_cast<std::size_t>(fill[static_cast<std::size_t>(e.i)]++)] = {k, e.j, true, from_i};
    m.adj_[static_cast<std::size_t>(fill[static_cast<std::size_t>(e.j)]++)] = {k, e.i, false, from_j};
  }
  return m;
}

double PairwiseModel::log_score(const Assignment& a) const {
  double s = constant_;
  for (int v = 0; v < num_variables(); ++v) s += unary(v)[static_cast<std::size_t>(a[static_cast<std::size_t>(v)])];
  for (int e = 0; e < num_edges(); ++e) {
    const Edge& ed = edges_[static_cast<std::size_t>(e)];
    s += edge_value(e, a[static_cast<std::size_t>(ed.i)], a[static_cast<std::size_t>(ed.j)]);
  }
  return s;
}

}  // namespace pgm
