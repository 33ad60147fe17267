#include "pgm/trw_s.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "detail/flattened_workspace.hpp"
#include "detail/pairwise_energy.hpp"
#include "detail/workspace.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Messages of both directions of every edge, flat.
class Messages {
 public:
  void assign(const PairwiseModel& m) {
    offset_.assign(2 * static_cast<std::size_t>(m.num_edges()) + 1, 0);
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
  /// Message number k = 2 e + (into e.i ? 1 : 0).
  double* at(std::int32_t k) { return data_.data() + offset_[static_cast<std::size_t>(k)]; }

 private:
  std::vector<std::size_t> offset_;
  std::vector<double> data_;
};

// Monotonic chains, flat: chain c's variables (in increasing order) at
// nodes[start[c] .. start[c + 1]), the edges between consecutive ones at
// edges[start[c] - c ..], one fewer.
class ChainCover {
 public:
  void assign(const PairwiseModel& m) {
    const int n = m.num_variables();
    count_.resize(static_cast<std::size_t>(n));
    backward_count_.resize(static_cast<std::size_t>(n));
    forward_offset_.assign(static_cast<std::size_t>(n) + 1, 0);
    forward_.clear();
    forward_.reserve(static_cast<std::size_t>(m.num_edges()));
    position_in_backward_.assign(static_cast<std::size_t>(m.num_edges()), -1);
    for (int s = 0; s < n; ++s) {
      int b = 0;
      for (const auto& inc : m.incident(s)) {
        if (inc.other < s) {
          position_in_backward_[static_cast<std::size_t>(inc.edge)] = b++;
        } else {
          forward_.push_back(inc.edge);
        }
      }
      forward_offset_[static_cast<std::size_t>(s) + 1] = static_cast<std::int64_t>(forward_.size());
      const int f = forward_count(s);
      backward_count_[static_cast<std::size_t>(s)] = b;
      count_[static_cast<std::size_t>(s)] = std::max({1, b, f});
    }
    // The k-th backward edge of a variable continues into its k-th forward
    // edge; unpaired forward edges start chains, unpaired backward ones end them.
    auto other = [&](int e, VarIndex s) {
      const auto& ed = m.edges()[static_cast<std::size_t>(e)];
      return ed.i == s ? ed.j : ed.i;
    };
    start_.clear();
    nodes_.clear();
    edges_.clear();
    edges_.reserve(static_cast<std::size_t>(m.num_edges()));  // every edge lies on one chain
    for (int s = 0; s < n; ++s) {
      const int b = backward_count_[static_cast<std::size_t>(s)];
      const int f = forward_count(s);
      if (b == 0 && f == 0) {
        start_.push_back(static_cast<std::int64_t>(nodes_.size()));
        nodes_.push_back(s);
        continue;
      }
      for (int k = b; k < f; ++k) {
        start_.push_back(static_cast<std::int64_t>(nodes_.size()));
        nodes_.push_back(s);
        int e = forward(s, k);
        while (true) {
          const VarIndex t = other(e, nodes_.back());
          edges_.push_back(e);
          nodes_.push_back(t);
          const int pos = position_in_backward_[static_cast<std::size_t>(e)];
          if (pos >= forward_count(t)) break;
          e = forward(t, pos);
        }
      }
    }
    start_.push_back(static_cast<std::int64_t>(nodes_.size()));
  }

  int num_chains() const { return static_cast<int>(start_.size()) - 1; }
  /// Number of variables of chain c (>= 1).
  int length(int c) const {
    return static_cast<int>(start_[static_cast<std::size_t>(c) + 1] - start_[static_cast<std::size_t>(c)]);
  }
  VarIndex node(int c, int k) const {
    return nodes_[static_cast<std::size_t>(start_[static_cast<std::size_t>(c)] + k)];
  }
  /// The edge between the k-th and (k + 1)-th variable of chain c.
  int edge(int c, int k) const { return edges_[static_cast<std::size_t>(start_[static_cast<std::size_t>(c)] - c + k)]; }
  /// Chains through variable s (>= 1).
  int count(VarIndex s) const { return count_[static_cast<std::size_t>(s)]; }

 private:
  int forward_count(int s) const {
    return static_cast<int>(forward_offset_[static_cast<std::size_t>(s) + 1] -
                            forward_offset_[static_cast<std::size_t>(s)]);
  }
  int forward(int s, int k) const {
    return forward_[static_cast<std::size_t>(forward_offset_[static_cast<std::size_t>(s)] + k)];
  }

  std::vector<int> count_;
  std::vector<std::int64_t> start_;
  std::vector<VarIndex> nodes_;
  std::vector<int> edges_;
  // Scratch: each variable's edges to later variables (CSR, incidence order),
  // its number of edges to earlier ones, and each edge's position among the
  // earlier-variable edges of its later endpoint.
  std::vector<std::int64_t> forward_offset_;
  std::vector<int> forward_;
  std::vector<int> backward_count_;
  std::vector<int> position_in_backward_;
};

}  // namespace

// Everything a solve allocates, kept by TrwS::Workspace.
struct detail::TrwSBuffers {
  PairwiseEnergy energy;
  ChainCover cover;
  Messages msg;
  std::vector<double> belief, w, cost, next;
  std::vector<int> x, best_x;
  // Per incidence of the model (CSR order), the number of the message into
  // its variable (Messages::at), and each variable's first incidence: the
  // passes read these rather than decode Incidence::edge.
  std::vector<std::int32_t> slot;
  std::vector<std::int64_t> first;
};

template class SolverWorkspace<detail::TrwSBuffers>;

void TrwS::Options::validate() const {
  if (max_iterations < 1) {
    throw OptionsError("trw-s: max_iterations must be at least 1, got " + std::to_string(max_iterations));
  }
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    throw OptionsError("trw-s: tolerance must be a finite number >= 0, got " + std::to_string(tolerance));
  }
  validate_max_seconds(max_seconds, "trw-s: ");
}

TrwS::TrwS(Options options) : options_(std::move(options)) { options_.validate(); }

MapResult TrwS::solve(const FactorGraph& graph) const {
  const Stopwatch watch;
  MapResult result = solve(PairwiseModel::from(graph, "trw-s"));
  result.seconds = watch.seconds();
  return result;
}

MapResult TrwS::solve(const PairwiseModel& model) const {
  Workspace workspace;
  return solve(model, workspace);
}

MapResult TrwS::solve(const PairwiseModel& model, Workspace& workspace) const {
  RunMonitor monitor(options_.callback, options_.max_seconds);
  detail::TrwSBuffers& buffers = detail::buffers_of(workspace);
  // Each table once: a pass reads it from either endpoint. (Keeping the
  // transposes too, as the model does, doubles what the passes read and made
  // iterations at K = 5 take 10 to 15 % longer.)
  buffers.energy.assign(model);
  const detail::PairwiseEnergy& energy = buffers.energy;
  const int n = model.num_variables();
  const auto& edges = model.edges();
  buffers.cover.assign(model);
  const ChainCover& cover = buffers.cover;
  Messages& msg = buffers.msg;
  msg.assign(model);
  std::vector<std::int32_t>& slot = buffers.slot;
  std::vector<std::int64_t>& first = buffers.first;
  slot.clear();
  first.resize(static_cast<std::size_t>(n) + 1);
  for (VarIndex s = 0; s < n; ++s) {
    first[static_cast<std::size_t>(s)] = static_cast<std::int64_t>(slot.size());
    for (const auto& inc : model.incident(s)) slot.push_back(2 * inc.edge + (inc.is_first ? 1 : 0));
  }
  first[static_cast<std::size_t>(n)] = static_cast<std::int64_t>(slot.size());

  const auto k_max = static_cast<std::size_t>(std::max(1, model.max_cardinality()));
  std::vector<double>& belief = buffers.belief;  // theta_s + all incoming messages
  std::vector<double>& w = buffers.w;
  std::vector<double>& cost = buffers.cost;
  std::vector<double>& next = buffers.next;
  belief.resize(k_max);
  w.resize(k_max);
  cost.resize(k_max);
  next.resize(k_max);

  auto collect = [&](VarIndex s) {
    const int ks = model.cardinality(s);
    const double* u = energy.unary(s);
    std::copy(u, u + ks, belief.begin());
    for (auto t = first[static_cast<std::size_t>(s)]; t < first[static_cast<std::size_t>(s) + 1]; ++t) {
      const double* m = msg.at(slot[static_cast<std::size_t>(t)]);
      for (int a = 0; a < ks; ++a) belief[static_cast<std::size_t>(a)] += m[a];
    }
  };

  // Sends the message of s to the other endpoint of incidence `inc`.
  // t: the incidence's number (CSR order). The message number's low bit says
  // whether s is the edge's first endpoint, so the orientation is known
  // without reading Incidence::is_first, and each orientation has a loop of
  // its own with a fixed table stride.
  auto send = [&](VarIndex s, const PairwiseModel::Incidence& inc, std::int64_t t) {
    const int ks = model.cardinality(s);
    const int kt = model.cardinality(inc.other);
    const double gamma = 1.0 / cover.count(s);
    const std::int32_t k = slot[static_cast<std::size_t>(t)];
    const double* back = msg.at(k);  // t -> s
    for (int a = 0; a < ks; ++a) w[static_cast<std::size_t>(a)] = gamma * belief[static_cast<std::size_t>(a)] - back[a];
    double* out = msg.at(k ^ 1);  // s -> t
    double lowest = kInf;
    if ((k & 1) != 0) {
      // s is i: entry (a, b) at a + ks * b, a column per label b of t.
      const double* p = energy.compact(inc.table);
      for (int b = 0; b < kt; ++b, p += ks) {
        double best = kInf;
        for (int a = 0; a < ks; ++a) best = std::min(best, w[static_cast<std::size_t>(a)] + p[a]);
        out[b] = best;
        lowest = std::min(lowest, best);
      }
    } else {
      // s is j: entry (b, a) at b + kt * a.
      const double* p = energy.compact(inc.table - static_cast<std::int64_t>(ks) * kt);
      for (int b = 0; b < kt; ++b) {
        double best = kInf;
        for (int a = 0; a < ks; ++a) best = std::min(best, w[static_cast<std::size_t>(a)] + p[b + kt * a]);
        out[b] = best;
        lowest = std::min(lowest, best);
      }
    }
    for (int b = 0; b < kt; ++b) out[b] -= lowest;
  };

  // Lower bound of the chain decomposition of the current reparameterisation.
  auto lower_bound = [&]() {
    double total = 0.0;
    for (int c = 0; c < cover.num_chains(); ++c) {
      VarIndex s = cover.node(c, 0);
      collect(s);
      int ks = model.cardinality(s);
      for (int a = 0; a < ks; ++a)
        cost[static_cast<std::size_t>(a)] = belief[static_cast<std::size_t>(a)] / cover.count(s);
      for (int k = 0; k + 1 < cover.length(c); ++k) {
        const int e = cover.edge(c, k);
        const VarIndex t = cover.node(c, k + 1);
        const int kt = model.cardinality(t);
        const auto& ed = edges[static_cast<std::size_t>(e)];
        const bool s_first = (ed.i == s);
        const double* to_s = msg.into(e, s_first);
        const double* to_t = msg.into(e, !s_first);
        // Table entry (x_i, x_j) at x_i + Ki * x_j; s is i when s_first.
        const double* p = energy.pair(e);
        const int ki = model.cardinality(ed.i);
        for (int b = 0; b < kt; ++b) {
          double best = kInf;
          for (int a = 0; a < ks; ++a) {
            const double pv = s_first ? p[a + ki * b] : p[b + ki * a];
            best = std::min(best, cost[static_cast<std::size_t>(a)] + pv - to_s[a]);
          }
          next[static_cast<std::size_t>(b)] = best - to_t[b];
        }
        collect(t);
        for (int b = 0; b < kt; ++b) {
          cost[static_cast<std::size_t>(b)] =
              next[static_cast<std::size_t>(b)] + belief[static_cast<std::size_t>(b)] / cover.count(t);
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
  std::vector<int>& x = buffers.x;
  x.assign(static_cast<std::size_t>(n), 0);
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
          const int xt = x[static_cast<std::size_t>(inc.other)];
          for (int a = 0; a < ks; ++a) {
            belief[static_cast<std::size_t>(a)] +=
                inc.is_first ? energy.pair(inc.edge, a, xt) : energy.pair(inc.edge, xt, a);
          }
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
  std::vector<int>& best_x = buffers.best_x;
  energy.unary_argmin(best_x);
  best_energy = energy.finite_energy(best_x);
  bool converged = false;

  for (int iter = 1; iter <= options_.max_iterations; ++iter) {
    for (VarIndex s = 0; s < n; ++s) {
      collect(s);
      auto t = first[static_cast<std::size_t>(s)];
      for (const auto& inc : model.incident(s)) {
        if (inc.other > s) send(s, inc, t);
        ++t;
      }
    }
    for (VarIndex s = n - 1; s >= 0; --s) {
      collect(s);
      auto t = first[static_cast<std::size_t>(s)];
      for (const auto& inc : model.incident(s)) {
        if (inc.other < s) send(s, inc, t);
        ++t;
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
    const double scale = 1.0 + std::abs(best_energy);
    converged = best_energy - best_bound <= options_.tolerance * scale || std::abs(rise) < options_.tolerance * scale;
    // The best energy on the model's own terms only when the callback is there to see it.
    const double reported = options_.callback ? model.energy(best_x) : 0.0;
    if (!monitor.iteration({iter, rise, reported}, converged)) break;
  }
  result.assignment = best_x;
  result.energy = model.energy(result.assignment);
  // The bound is on the hard-cost energy, which never exceeds the true one;
  // rounding may push it past a proven optimum by a few ulps.
  double bound = best_bound - model.constant();
  if (bound > result.energy && bound - result.energy <= 1e-9 * (1.0 + std::abs(result.energy))) {
    bound = result.energy;
  }
  result.lower_bound = bound;
  monitor.finish(result, converged ? StopReason::kConverged : StopReason::kIterationLimit);
  return result;
}

MapResult TrwS::solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return detail::solve_flattened<Workspace>(
      graph, slot, "trw-s", [&](const PairwiseModel& m, Workspace& workspace) { return solve(m, workspace); });
}

}  // namespace pgm
