#include "pgm/trw_s.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "detail/pairwise_energy.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Messages of both directions of every edge, flat.
class Messages {
 public:
  explicit Messages(const PairwiseModel& m) : offset_(2 * static_cast<std::size_t>(m.num_edges()) + 1, 0) {
    for (int e = 0; e < m.num_edges(); ++e) {
      const auto& ed = m.edges()[static_cast<std::size_t>(e)];
      const auto k = 2 * static_cast<std::size_t>(e);
      offset_[k + 1] = offset_[k] + static_cast<std::size_t>(m.cardinality(ed.j));      // i -> j
      offset_[k + 2] = offset_[k + 1] + static_cast<std::size_t>(m.cardinality(ed.i));  // j -> i
    }
    data_.assign(offset_.back(), 0.0);
  }
  /// Message along edge e into its endpoint j (to_first = false) or i (true).
  double* into(int e, bool to_first) {
    return data_.data() + offset_[2 * static_cast<std::size_t>(e) + (to_first ? 1 : 0)];
  }
  const double* into(int e, bool to_first) const {
    return data_.data() + offset_[2 * static_cast<std::size_t>(e) + (to_first ? 1 : 0)];
  }

 private:
  std::vector<std::size_t> offset_;
  std::vector<double> data_;
};

// One monotonic chain: its variables in increasing order and the edges
// between consecutive ones.
struct Chain {
  std::vector<VarIndex> nodes;
  std::vector<int> edges;
};

struct ChainCover {
  std::vector<Chain> chains;
  std::vector<int> count;  // chains through each variable (>= 1)
};

ChainCover cover_by_chains(const PairwiseModel& m) {
  const int n = m.num_variables();
  std::vector<std::vector<int>> backward(static_cast<std::size_t>(n));
  std::vector<std::vector<int>> forward(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s) {
    for (const auto& inc : m.incident(s)) {
      (inc.other < s ? backward : forward)[static_cast<std::size_t>(s)].push_back(inc.edge);
    }
  }
  ChainCover cover;
  cover.count.resize(static_cast<std::size_t>(n));
  // The k-th backward edge of a variable continues into its k-th forward
  // edge; unpaired forward edges start chains, unpaired backward ones end them.
  std::vector<int> position_in_backward(static_cast<std::size_t>(m.num_edges()), -1);
  for (int s = 0; s < n; ++s) {
    const auto& b = backward[static_cast<std::size_t>(s)];
    for (std::size_t k = 0; k < b.size(); ++k) position_in_backward[static_cast<std::size_t>(b[k])] = static_cast<int>(k);
    cover.count[static_cast<std::size_t>(s)] =
        std::max<int>({1, static_cast<int>(b.size()), static_cast<int>(forward[static_cast<std::size_t>(s)].size())});
  }
  auto other = [&](int e, VarIndex s) {
    const auto& ed = m.edges()[static_cast<std::size_t>(e)];
    return ed.i == s ? ed.j : ed.i;
  };
  for (int s = 0; s < n; ++s) {
    const auto& b = backward[static_cast<std::size_t>(s)];
    const auto& f = forward[static_cast<std::size_t>(s)];
    if (b.empty() && f.empty()) {
      cover.chains.push_back({{s}, {}});
      continue;
    }
    for (std::size_t k = b.size(); k < f.size(); ++k) {
      Chain c;
      c.nodes.push_back(s);
      int e = f[k];
      while (true) {
        const VarIndex t = other(e, c.nodes.back());
        c.edges.push_back(e);
        c.nodes.push_back(t);
        const auto pos = static_cast<std::size_t>(position_in_backward[static_cast<std::size_t>(e)]);
        const auto& ft = forward[static_cast<std::size_t>(t)];
        if (pos >= ft.size()) break;
        e = ft[pos];
      }
      cover.chains.push_back(std::move(c));
    }
  }
  return cover;
}

}  // namespace

void TrwS::Options::validate() const {
  if (max_iterations < 1) {
    throw OptionsError("trw-s: max_iterations must be at least 1, got " + std::to_string(max_iterations));
  }
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    throw OptionsError("trw-s: tolerance must be a finite number >= 0, got " + std::to_string(tolerance));
  }
}

TrwS::TrwS(Options options) : options_(std::move(options)) { options_.validate(); }

MapResult TrwS::solve(const FactorGraph& graph) const {
  const auto start = std::chrono::steady_clock::now();
  MapResult result = solve(PairwiseModel::from(graph, "trw-s"));
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

MapResult TrwS::solve(const PairwiseModel& model) const {
  const auto start = std::chrono::steady_clock::now();
  // Both orientations: every pass reads a table from the sending endpoint.
  const detail::PairwiseEnergy energy(model, true);
  const int n = model.num_variables();
  const auto& edges = model.edges();
  const ChainCover cover = cover_by_chains(model);
  Messages msg(model);

  const auto k_max = static_cast<std::size_t>(std::max(1, model.max_cardinality()));
  std::vector<double> belief(k_max);  // theta_s + all incoming messages
  std::vector<double> w(k_max);
  std::vector<double> cost(k_max), next(k_max);

  auto collect = [&](VarIndex s) {
    const int ks = model.cardinality(s);
    const double* u = energy.unary(s);
    std::copy(u, u + ks, belief.begin());
    for (const auto& inc : model.incident(s)) {
      const double* m = msg.into(inc.edge, inc.is_first);
      for (int a = 0; a < ks; ++a) belief[static_cast<std::size_t>(a)] += m[a];
    }
  };

  // Sends the message of s to the other endpoint of incidence `inc`.
  auto send = [&](VarIndex s, const PairwiseModel::Incidence& inc) {
    const int ks = model.cardinality(s);
    const int kt = model.cardinality(inc.other);
    const double gamma = 1.0 / cover.count[static_cast<std::size_t>(s)];
    const double* back = msg.into(inc.edge, inc.is_first);  // t -> s
    for (int a = 0; a < ks; ++a) w[static_cast<std::size_t>(a)] = gamma * belief[static_cast<std::size_t>(a)] - back[a];
    double* out = msg.into(inc.edge, !inc.is_first);  // s -> t
    const double* p = energy.oriented(inc.table);     // (x_s, x_t) at x_s + Ks * x_t
    double lowest = kInf;
    for (int b = 0; b < kt; ++b) {
      double best = kInf;
      const double* col = p + static_cast<std::ptrdiff_t>(ks) * b;
      for (int a = 0; a < ks; ++a) best = std::min(best, w[static_cast<std::size_t>(a)] + col[a]);
      out[b] = best;
      lowest = std::min(lowest, best);
    }
    for (int b = 0; b < kt; ++b) out[b] -= lowest;
  };

  // Lower bound of the chain decomposition of the current reparameterisation.
  auto lower_bound = [&]() {
    double total = 0.0;
    for (const Chain& c : cover.chains) {
      VarIndex s = c.nodes[0];
      collect(s);
      int ks = model.cardinality(s);
      for (int a = 0; a < ks; ++a) {
        cost[static_cast<std::size_t>(a)] = belief[static_cast<std::size_t>(a)] / cover.count[static_cast<std::size_t>(s)];
      }
      for (std::size_t k = 0; k < c.edges.size(); ++k) {
        const int e = c.edges[k];
        const VarIndex t = c.nodes[k + 1];
        const int kt = model.cardinality(t);
        const auto& ed = edges[static_cast<std::size_t>(e)];
        const bool s_first = (ed.i == s);
        const double* to_s = msg.into(e, s_first);
        const double* to_t = msg.into(e, !s_first);
        // The table oriented from s: (x_s, x_t) at x_s + Ks * x_t.
        const double* p = energy.pair(e) + (s_first ? 0 : static_cast<std::ptrdiff_t>(ks) * kt);
        for (int b = 0; b < kt; ++b) {
          double best = kInf;
          const double* col = p + static_cast<std::ptrdiff_t>(ks) * b;
          for (int a = 0; a < ks; ++a) best = std::min(best, cost[static_cast<std::size_t>(a)] + col[a] - to_s[a]);
          next[static_cast<std::size_t>(b)] = best - to_t[b];
        }
        collect(t);
        for (int b = 0; b < kt; ++b) {
          cost[static_cast<std::size_t>(b)] =
              next[static_cast<std::size_t>(b)] + belief[static_cast<std::size_t>(b)] / cover.count[static_cast<std::size_t>(t)];
        }
        s = t;
        ks = kt;
      }
      total += *std::min_element(cost.begin(), cost.begin() + ks);
    }
    return total;
  };

  // Sequential labelling: earlier variables by their chosen labels, later
  // ones through their messages.
  std::vector<int> x(static_cast<std::size_t>(n), 0);
  auto label = [&]() {
    for (VarIndex s = 0; s < n; ++s) {
      const int ks = model.cardinality(s);
      const double* u = energy.unary(s);
      std::copy(u, u + ks, belief.begin());
      for (const auto& inc : model.incident(s)) {
        if (inc.other > s) {
          const double* m = msg.into(inc.edge, inc.is_first);
          for (int a = 0; a < ks; ++a) belief[static_cast<std::size_t>(a)] += m[a];
        } else {
          const double* col = energy.oriented(inc.table) + static_cast<std::ptrdiff_t>(ks) * x[static_cast<std::size_t>(inc.other)];
          for (int a = 0; a < ks; ++a) belief[static_cast<std::size_t>(a)] += col[a];
        }
      }
      x[static_cast<std::size_t>(s)] =
          static_cast<int>(std::min_element(belief.begin(), belief.begin() + ks) - belief.begin());
    }
  };

  MapResult result;
  double best_bound = -kInf;
  double previous_bound = -kInf;
  double best_energy = kInf;
  std::vector<int> best_x = energy.unary_argmin();
  best_energy = energy.finite_energy(best_x);

  for (int iter = 1; iter <= options_.max_iterations; ++iter) {
    for (VarIndex s = 0; s < n; ++s) {
      collect(s);
      for (const auto& inc : model.incident(s)) {
        if (inc.other > s) send(s, inc);
      }
    }
    for (VarIndex s = n - 1; s >= 0; --s) {
      collect(s);
      for (const auto& inc : model.incident(s)) {
        if (inc.other < s) send(s, inc);
      }
    }
    label();
    const double e = energy.finite_energy(x);
    if (e < best_energy) {
      best_energy = e;
      best_x = x;
    }
    const double bound = lower_bound();
    const double rise = iter == 1 ? kInf : bound - previous_bound;
    previous_bound = bound;
    best_bound = std::max(best_bound, bound);
    result.iterations = iter;
    result.last_change = rise;
    const double scale = 1.0 + std::abs(best_energy);
    if (best_energy - best_bound <= options_.tolerance * scale ||
        std::abs(rise) < options_.tolerance * scale) {
      result.converged = true;
      break;
    }
    if (options_.callback &&
        !options_.callback({iter, rise, model.energy(best_x)})) {
      break;
    }
  }
  result.assignment = std::move(best_x);
  result.energy = model.energy(result.assignment);
  // The bound is on the hard-cost energy, which never exceeds the true one;
  // rounding may push it past a proven optimum by a few ulps.
  double bound = best_bound - model.constant();
  if (bound > result.energy && bound - result.energy <= 1e-9 * (1.0 + std::abs(result.energy))) {
    bound = result.energy;
  }
  result.lower_bound = bound;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace pgm
