#pragma once
// Private machinery shared by the single-variable local search methods (ICM,
// greedy ICM): the local log-score of every label of one variable with the
// rest of the assignment fixed, on the pairwise fast path or on any factor
// graph, plus the start assignments.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "pgm/factor_graph.hpp"
#include "pgm/icm.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm::detail {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

/// Index of the first largest entry. The largest value so far is kept rather
/// than reloaded as s[best]: the same comparisons, with one load less each.
inline int argmax(const double* s, int k) {
  int best = 0;
  double top = s[0];
  for (int l = 1; l < k; ++l) {
    if (s[l] > top) {
      top = s[l];
      best = l;
    }
  }
  return best;
}

/// Local scores on the pairwise view.
class PairwiseLocal {
 public:
  explicit PairwiseLocal(const PairwiseModel& m) : m_(m) {}

  int num_variables() const { return m_.num_variables(); }
  int cardinality(VarIndex v) const { return m_.cardinality(v); }
  int max_cardinality() const { return m_.max_cardinality(); }
  std::span<const double> unary(VarIndex v) const { return m_.unary(v); }

  /// out[l] = log-score terms of `v` at label l, the others as in `x`;
  /// returns the first l with the largest out[l].
  int best_label(VarIndex v, const int* x, double* __restrict__ out) const {
    return best_label_by_size(std::make_integer_sequence<int, kFixedLabels>(), v, x, out);
  }

  template <class F>
  void for_each_neighbour(VarIndex v, F&& f) const {
    for (const PairwiseModel::Incidence& inc : m_.incident(v)) f(inc.other);
  }

  double log_score(const int* x) const {
    double s = m_.constant();
    for (int v = 0; v < m_.num_variables(); ++v) s += m_.unary(v)[static_cast<std::size_t>(x[v])];
    const double* pw = m_.pairwise().data();
    for (const PairwiseModel::Edge& e : m_.edges()) {
      s += pw[e.offset + x[e.i] + static_cast<std::int64_t>(m_.cardinality(e.i)) * x[e.j]];
    }
    return s;
  }

 private:
  // Label counts up to this get a loop of fixed length, whose running sums the
  // compiler keeps in registers.
  static constexpr int kFixedLabels = 16;

  // Every incidence adds one contiguous column of the table oriented from v
  // (the labels of v against the other endpoint's label). Both paths add the
  // columns in incidence order, so they give the same sums.
  template <int... K>
  int best_label_by_size(std::integer_sequence<int, K...>, VarIndex v, const int* x, double* __restrict__ out) const {
    const int k = m_.cardinality(v);
    int best = 0;
    if (!((k == K + 1 && (best = best_label_fixed<K + 1>(v, x, out), true)) || ...)) {
      scores_any(k, v, x, out);
      best = argmax(out, k);
    }
    return best;
  }

  template <int K>
  int best_label_fixed(VarIndex v, const int* x, double* __restrict__ out) const {
    const double* u = m_.unary(v).data();
    double s[K];
    for (int l = 0; l < K; ++l) s[l] = u[l];
    const double* tab = m_.oriented_pairwise().data();
    for (const PairwiseModel::Incidence& inc : m_.incident(v)) {
      const double* __restrict__ col = tab + inc.table + K * x[inc.other];
      for (int l = 0; l < K; ++l) s[l] += col[l];
    }
    for (int l = 0; l < K; ++l) out[l] = s[l];
    return argmax(s, K);
  }

  void scores_any(int k, VarIndex v, const int* x, double* __restrict__ out) const {
    const double* u = m_.unary(v).data();
    for (int l = 0; l < k; ++l) out[l] = u[l];
    const double* tab = m_.oriented_pairwise().data();
    for (const PairwiseModel::Incidence& inc : m_.incident(v)) {
      const double* __restrict__ col = tab + inc.table + static_cast<std::int64_t>(k) * x[inc.other];
      for (int l = 0; l < k; ++l) out[l] += col[l];
    }
  }

  const PairwiseModel& m_;
};

/// Local scores on any factor graph.
class GeneralLocal {
 public:
  explicit GeneralLocal(const FactorGraph& g) : g_(g) {
    const int n = g.num_variables();
    unary_offset_.resize(static_cast<std::size_t>(n) + 1, 0);
    for (int v = 0; v < n; ++v)
      unary_offset_[static_cast<std::size_t>(v) + 1] = unary_offset_[static_cast<std::size_t>(v)] + g.cardinality(v);
    unary_.assign(static_cast<std::size_t>(unary_offset_.back()), 0.0);
    for (const Factor& f : g.factors()) {
      if (f.arity() != 1) continue;
      double* u = unary_.data() + unary_offset_[static_cast<std::size_t>(f.scope()[0])];
      for (Eigen::Index a = 0; a < f.log_table().size(); ++a) u[a] += f.log_table()[a];
    }
    // Variable adjacency through shared factors (CSR, no duplicates).
    std::vector<std::vector<VarIndex>> nb(static_cast<std::size_t>(n));
    for (const Factor& f : g.factors()) {
      for (VarIndex a : f.scope()) {
        for (VarIndex b : f.scope()) {
          if (a != b) nb[static_cast<std::size_t>(a)].push_back(b);
        }
      }
    }
    nb_offset_.assign(static_cast<std::size_t>(n) + 1, 0);
    for (int v = 0; v < n; ++v) {
      auto& l = nb[static_cast<std::size_t>(v)];
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
      nb_offset_[static_cast<std::size_t>(v) + 1] =
          nb_offset_[static_cast<std::size_t>(v)] + static_cast<std::int64_t>(l.size());
      nb_.insert(nb_.end(), l.begin(), l.end());
    }
  }

  int num_variables() const { return g_.num_variables(); }
  int cardinality(VarIndex v) const { return g_.cardinality(v); }
  int max_cardinality() const { return g_.max_cardinality(); }
  std::span<const double> unary(VarIndex v) const {
    return {unary_.data() + unary_offset_[static_cast<std::size_t>(v)], static_cast<std::size_t>(g_.cardinality(v))};
  }

  /// As PairwiseLocal::best_label.
  int best_label(VarIndex v, const int* x, double* out) const {
    const int k = g_.cardinality(v);
    std::fill(out, out + k, 0.0);
    for (const FactorSlot& s : g_.factors_of(v)) {
      const Factor& f = g_.factor(s.factor);
      const auto& t = f.log_table();
      std::size_t base = 0;
      for (int p = 0; p < f.arity(); ++p) {
        if (p == s.position) continue;
        base += f.stride(p) * static_cast<std::size_t>(x[f.scope()[static_cast<std::size_t>(p)]]);
      }
      const std::size_t st = f.stride(s.position);
      for (int l = 0; l < k; ++l) out[l] += t[static_cast<Eigen::Index>(base + st * static_cast<std::size_t>(l))];
    }
    return argmax(out, k);
  }

  template <class F>
  void for_each_neighbour(VarIndex v, F&& f) const {
    const auto b = nb_offset_[static_cast<std::size_t>(v)];
    const auto e = nb_offset_[static_cast<std::size_t>(v) + 1];
    for (auto k = b; k < e; ++k) f(nb_[static_cast<std::size_t>(k)]);
  }

  double log_score(const int* x) const {
    double s = 0.0;
    for (const Factor& f : g_.factors()) {
      std::size_t idx = 0;
      for (int p = 0; p < f.arity(); ++p)
        idx += f.stride(p) * static_cast<std::size_t>(x[f.scope()[static_cast<std::size_t>(p)]]);
      s += f.log_table()[static_cast<Eigen::Index>(idx)];
    }
    return s;
  }

 private:
  const FactorGraph& g_;
  std::vector<std::int64_t> unary_offset_;
  std::vector<double> unary_;
  std::vector<std::int64_t> nb_offset_;
  std::vector<VarIndex> nb_;
};

/// Throws ModelError unless a given start assignment (start == kGiven) has one
/// label in range per variable of cardinalities `card`.
inline void check_initial(IcmStart start, const Assignment& initial, const std::vector<int>& card) {
  if (start != IcmStart::kGiven) return;
  if (initial.size() != card.size()) {
    throw ModelError("initial assignment has " + std::to_string(initial.size()) + " labels, the graph has " +
                     std::to_string(card.size()) + " variables");
  }
  for (std::size_t v = 0; v < card.size(); ++v) {
    if (initial[v] < 0 || initial[v] >= card[v]) {
      throw ModelError("initial assignment: label " + std::to_string(initial[v]) + " of variable " + std::to_string(v) +
                       " is outside [0, " + std::to_string(card[v]) + ")");
    }
  }
}

template <class Local>
void unary_maximum_start(const Local& local, int* x) {
  for (int v = 0; v < local.num_variables(); ++v) {
    const auto u = local.unary(v);
    x[v] = argmax(u.data(), static_cast<int>(u.size()));
  }
}

template <class Local>
void random_start(const Local& local, std::mt19937_64& rng, int* x) {
  for (int v = 0; v < local.num_variables(); ++v) {
    std::uniform_int_distribution<int> d(0, local.cardinality(v) - 1);
    x[v] = d(rng);
  }
}

/// Energy decrease from `before` to `after` without inf - inf.
inline double energy_decrease(double before, double after) { return before == after ? 0.0 : before - after; }

}  // namespace pgm::detail
