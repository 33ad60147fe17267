#include "pgm/pairwise_model.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <string>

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
  PairwiseModel m;
  m.assign(graph, method);
  return m;
}

PairwiseModel PairwiseModel::from(const FactorGraph& graph) {
  PairwiseModel m;
  m.assign(graph);
  return m;
}

void PairwiseModel::assign(const FactorGraph& graph, std::string_view method) {
  if (!method.empty() && !graph.is_pairwise()) {
    for (int f = 0; f < graph.num_factors(); ++f) {
      if (graph.factor(f).arity() > 2) {
        throw ModelError(
            std::string(method) + " takes only factors of one or two variables; " + describe_factor(graph, f) +
            " (junction-tree, brute-force, lbp, icm, greedy-icm, gibbs and mean-field take any factor graph)");
      }
    }
  }
  reset(graph.cardinalities());
  std::int64_t edges = 0, entries = 0;
  for (const Factor& f : graph.factors()) {
    if (f.arity() != 2) continue;
    ++edges;
    entries += static_cast<std::int64_t>(f.size());
  }
  reserve(edges, entries);
  for (int fi = 0; fi < graph.num_factors(); ++fi) {
    const Factor& f = graph.factor(fi);
    const auto& t = f.log_table();
    switch (f.arity()) {
      case 0: add_constant(t[0]); break;
      case 1: {
        const std::span<double> u = mutable_unary(f.scope()[0]);
        for (std::size_t a = 0; a < u.size(); ++a) u[a] += t[static_cast<Eigen::Index>(a)];
        break;
      }
      case 2: {
        const std::span<double> p = add_edge(f.scope()[0], f.scope()[1]);
        std::copy_n(t.data(), p.size(), p.begin());
        break;
      }
      default:
        throw ModelError("the pairwise view needs factors of one or two variables; " + describe_factor(graph, fi));
    }
  }
  finalize();
}

void PairwiseModel::reset(std::span<const int> cardinalities) {
  for (std::size_t v = 0; v < cardinalities.size(); ++v) {
    if (cardinalities[v] < 1) {
      throw ModelError("pairwise model: variable " + std::to_string(v) + " has cardinality " +
                       std::to_string(cardinalities[v]) + ", expected at least 1");
    }
  }
  const std::size_t n = cardinalities.size();
  cardinality_.assign(cardinalities.begin(), cardinalities.end());
  max_cardinality_ = 0;
  unary_offset_.resize(n + 1);
  std::int64_t off = 0;
  for (std::size_t v = 0; v < n; ++v) {
    unary_offset_[v] = off;
    off += cardinality_[v];
    max_cardinality_ = std::max(max_cardinality_, cardinality_[v]);
  }
  unary_offset_[n] = off;
  unary_.assign(static_cast<std::size_t>(off), 0.0);
  edges_.clear();
  tables_.clear();
  adj_offset_.assign(n + 1, 0);
  adj_.clear();
  constant_ = 0.0;
}

std::span<double> PairwiseModel::mutable_unary(VarIndex v) {
  if (v < 0 || v >= num_variables()) {
    throw ModelError("pairwise model: variable " + std::to_string(v) + " is out of range [0, " +
                     std::to_string(num_variables()) + ")");
  }
  const auto b = static_cast<std::size_t>(unary_offset_[static_cast<std::size_t>(v)]);
  return {unary_.data() + b, static_cast<std::size_t>(cardinality(v))};
}

std::span<double> PairwiseModel::add_edge(VarIndex i, VarIndex j) {
  const int n = num_variables();
  if (i < 0 || i >= n || j < 0 || j >= n || i == j) {
    throw ModelError("pairwise model: edge (" + std::to_string(i) + ", " + std::to_string(j) +
                     ") needs two distinct variables in [0, " + std::to_string(n) + ")");
  }
  if (static_cast<std::int64_t>(edges_.size()) >= kMaxEdges) {
    throw ModelError("pairwise model: more than " + std::to_string(kMaxEdges) + " edges");
  }
  const auto offset = static_cast<std::int64_t>(tables_.size());
  const auto size = static_cast<std::size_t>(cardinality(i)) * static_cast<std::size_t>(cardinality(j));
  edges_.push_back({i, j, offset});
  // Room for the transpose, which finalize() writes.
  tables_.resize(tables_.size() + 2 * size, 0.0);
  return {tables_.data() + offset, size};
}

void PairwiseModel::reserve(std::int64_t edges, std::int64_t table_entries) {
  if (edges > 0) edges_.reserve(static_cast<std::size_t>(edges));
  if (table_entries > 0) tables_.reserve(2 * static_cast<std::size_t>(table_entries));
}

namespace {

bool valid_log_potential(double x) { return !std::isnan(x) && x != std::numeric_limits<double>::infinity(); }

std::string as_text(double x) {
  if (std::isnan(x)) return "NaN";
  return x > 0 ? "+infinity" : std::to_string(x);
}

}  // namespace

void PairwiseModel::check_values() const {
  for (int v = 0; v < num_variables(); ++v) {
    const auto u = unary(v);
    for (std::size_t a = 0; a < u.size(); ++a) {
      if (!valid_log_potential(u[a])) {
        throw ModelError("pairwise model: unary log-potential " + std::to_string(a) + " of variable " +
                         std::to_string(v) + " is " + as_text(u[a]) + "; expected a number or -infinity");
      }
    }
  }
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const Edge& e = edges_[k];
    const int ki = cardinality(e.i);
    const int kj = cardinality(e.j);
    const double* t = tables_.data() + e.offset;
    for (int b = 0; b < kj; ++b) {
      for (int a = 0; a < ki; ++a) {
        const double x = t[a + ki * b];
        if (!valid_log_potential(x)) {
          throw ModelError("pairwise model: edge " + std::to_string(k) + " (variables " + std::to_string(e.i) + ", " +
                           std::to_string(e.j) + ") has log-potential " + as_text(x) + " at labels (" +
                           std::to_string(a) + ", " + std::to_string(b) + "); expected a number or -infinity");
        }
      }
    }
  }
}

void PairwiseModel::build_incidence() {
  const std::size_t n = cardinality_.size();
  adj_offset_.assign(n + 1, 0);
  for (const Edge& e : edges_) {
    ++adj_offset_[static_cast<std::size_t>(e.i)];
    ++adj_offset_[static_cast<std::size_t>(e.j)];
  }
  // Each variable's end position, then filled backwards from there: the
  // incidences come out in edge order and adj_offset_[v] ends at v's start.
  std::int64_t run = 0;
  for (std::size_t v = 0; v < n; ++v) {
    run += adj_offset_[v];
    adj_offset_[v] = run;
  }
  adj_offset_[n] = run;
  adj_.resize(static_cast<std::size_t>(run));
  for (auto k = static_cast<std::int32_t>(edges_.size()); k-- > 0;) {
    const Edge& e = edges_[static_cast<std::size_t>(k)];
    const std::int64_t from_i = e.offset;
    const std::int64_t from_j = from_i + static_cast<std::int64_t>(cardinality(e.i)) * cardinality(e.j);
    adj_[static_cast<std::size_t>(--adj_offset_[static_cast<std::size_t>(e.j)])] = {k, false, e.i, from_j};
    adj_[static_cast<std::size_t>(--adj_offset_[static_cast<std::size_t>(e.i)])] = {k, true, e.j, from_i};
  }
}

bool PairwiseModel::merge_parallel_edges(bool check_first) {
  const int n = num_variables();
  seen_by_.assign(static_cast<std::size_t>(n), -1);
  seen_edge_.resize(static_cast<std::size_t>(n));
  bool parallel = false;
  // Each unordered pair is looked at from its lower endpoint, whose incidences
  // are in edge order: the first edge seen on a pair is the one kept.
  for (VarIndex v = 0; v < n; ++v) {
    for (const Incidence& inc : incident(v)) {
      if (inc.other < v) continue;
      const auto o = static_cast<std::size_t>(inc.other);
      if (seen_by_[o] == v) {
        if (!parallel) {
          parallel = true;
          merged_into_.resize(edges_.size());
          for (std::size_t k = 0; k < edges_.size(); ++k) merged_into_[k] = static_cast<std::int32_t>(k);
        }
        merged_into_[static_cast<std::size_t>(inc.edge)] = seen_edge_[o];
      } else {
        seen_by_[o] = v;
        seen_edge_[o] = inc.edge;
      }
    }
  }
  if (!parallel) return false;
  if (check_first) check_values();
  // Sums in order of addition, as from() sums parallel factors.
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const auto t = static_cast<std::size_t>(merged_into_[k]);
    if (t == k) continue;
    const Edge& src = edges_[k];
    const Edge& dst = edges_[t];
    const int ki = cardinality(src.i);
    const int kj = cardinality(src.j);
    const double* s = tables_.data() + src.offset;
    double* d = tables_.data() + dst.offset;
    const bool same = (dst.i == src.i);
    for (int b = 0; b < kj; ++b) {
      for (int a = 0; a < ki; ++a) {
        const double x = s[a + ki * b];
        if (same) {
          d[a + ki * b] += x;
        } else {
          d[b + kj * a] += x;
        }
      }
    }
  }
  std::size_t kept = 0;
  std::int64_t off = 0;
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    if (static_cast<std::size_t>(merged_into_[k]) != k) continue;
    const Edge e = edges_[k];
    const std::int64_t size = static_cast<std::int64_t>(cardinality(e.i)) * cardinality(e.j);
    // off <= e.offset: a forward copy never overwrites what it has still to
    // read. The transposes are written afterwards.
    std::copy_n(tables_.data() + e.offset, size, tables_.data() + off);
    edges_[kept++] = {e.i, e.j, off};
    off += 2 * size;
  }
  edges_.resize(kept);
  tables_.resize(static_cast<std::size_t>(off));
  build_incidence();
  return true;
}

void PairwiseModel::finalize() {
  build_incidence();
  // Parallel edges are summed, after checking the values as given. Without
  // them (the usual case) each table is checked as its transpose is written,
  // in one pass over the tables; a bad value has check_values() name it.
  const bool merged = merge_parallel_edges(/*check_first=*/true);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // A value that is not finite has all exponent bits set: adding one to the
  // exponent field then carries into the sign bit. The test is integer
  // arithmetic that vectorises; only a block holding an infinity or a NaN is
  // then looked at value by value (-inf is a valid log-potential).
  const auto special = [](const double* x, std::size_t size) {
    constexpr std::uint64_t kExponent = 0x7ff0000000000000ULL;
    constexpr std::uint64_t kExponentOne = 0x0010000000000000ULL;
    std::uint64_t any = 0;
    for (std::size_t k = 0; k < size; ++k) any |= (std::bit_cast<std::uint64_t>(x[k]) & kExponent) + kExponentOne;
    return (any >> 63) != 0;
  };
  const auto check = [&](const double* x, std::size_t size) {
    if (!special(x, size)) return;
    for (std::size_t k = 0; k < size; ++k) {
      if (!(x[k] < kInf)) check_values();  // NaN or +inf: throws, naming it
    }
  };
  if (!merged) check(unary_.data(), unary_.size());
  // Each table's transpose (oriented from e.j) right after it.
  for (const Edge& e : edges_) {
    const int ki = cardinality(e.i);
    const int kj = cardinality(e.j);
    const double* t = tables_.data() + e.offset;
    double* tt = tables_.data() + e.offset + static_cast<std::ptrdiff_t>(ki) * kj;
    if (!merged) check(t, static_cast<std::size_t>(ki) * static_cast<std::size_t>(kj));
    // Two columns of the table at a time become two rows' pairs of entries
    // of the transpose (pairs the compiler moves as one vector).
    int b = 0;
    for (; b + 2 <= kj; b += 2) {
      const double* c0 = t + static_cast<std::ptrdiff_t>(ki) * b;
      const double* c1 = c0 + ki;
      double* r = tt + b;
      for (int a = 0; a < ki; ++a, r += kj) {
        r[0] = c0[a];
        r[1] = c1[a];
      }
    }
    for (; b < kj; ++b) {
      for (int a = 0; a < ki; ++a) tt[b + kj * a] = t[a + ki * b];
    }
  }
}

FactorGraph PairwiseModel::to_factor_graph() const {
  FactorGraph g;
  for (int v = 0; v < num_variables(); ++v) g.add_variable(cardinality(v));
  for (int v = 0; v < num_variables(); ++v) {
    const auto u = unary(v);
    g.add_unary(v, Eigen::Map<const Eigen::ArrayXd>(u.data(), static_cast<Eigen::Index>(u.size())));
  }
  for (const Edge& e : edges_) {
    const Eigen::Index size = static_cast<Eigen::Index>(cardinality(e.i)) * cardinality(e.j);
    g.add_factor({e.i, e.j}, Eigen::Map<const Eigen::ArrayXd>(tables_.data() + e.offset, size));
  }
  if (constant_ != 0.0) g.add_factor({}, Eigen::ArrayXd::Constant(1, constant_));
  return g;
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
