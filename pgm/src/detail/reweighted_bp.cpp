#include "reweighted_bp.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace pgm::detail {

namespace {

constexpr std::size_t uz(std::int64_t x) { return static_cast<std::size_t>(x); }

// log sum_k exp(x[k]) of a non-empty array of finite values.
double log_sum_exp(const double* x, int n) {
  double m = x[0];
  for (int k = 1; k < n; ++k) m = std::max(m, x[k]);
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += std::exp(x[k] - m);
  return m + std::log(s);
}

// Normalises the log message `m` to sum 1 and floors it.
void normalise(double* m, int n) {
  const double z = log_sum_exp(m, n);
  for (int k = 0; k < n; ++k) m[k] = std::max(m[k] - z, kLogMessageFloor);
}

}  // namespace

ReweightedBp::ReweightedBp(std::vector<int> num_classes, std::vector<std::int64_t> unary_offset, std::vector<int> first,
                           std::vector<int> second, std::vector<std::int64_t> pairwise_offset, std::vector<double> rho)
    : num_classes_(std::move(num_classes)),
      unary_offset_(std::move(unary_offset)),
      first_(std::move(first)),
      second_(std::move(second)),
      pairwise_offset_(std::move(pairwise_offset)),
      rho_(std::move(rho)) {
  const int n = num_nodes();
  const int m = num_edges();
  assert(unary_offset_.size() == num_classes_.size());
  assert(second_.size() == first_.size() && pairwise_offset_.size() == first_.size() && rho_.size() == first_.size());
  for (int k : num_classes_) max_classes_ = std::max(max_classes_, k);
  incidence_offset_.assign(uz(n) + 1, 0);
  for (int e = 0; e < m; ++e) {
    assert(first_[uz(e)] != second_[uz(e)]);
    assert(rho_[uz(e)] > 0.0 && rho_[uz(e)] <= 1.0);
    ++incidence_offset_[uz(first_[uz(e)]) + 1];
    ++incidence_offset_[uz(second_[uz(e)]) + 1];
  }
  for (int i = 0; i < n; ++i) incidence_offset_[uz(i) + 1] += incidence_offset_[uz(i)];
  incidence_.resize(uz(2 * m));
  std::vector<int> fill(incidence_offset_.begin(), incidence_offset_.end() - 1);
  for (int e = 0; e < m; ++e) {
    incidence_[uz(fill[uz(first_[uz(e)])]++)] = 2 * e;
    incidence_[uz(fill[uz(second_[uz(e)])]++)] = 2 * e + 1;
  }
  message_offset_.assign(uz(m) + 1, 0);
  for (int e = 0; e < m; ++e)
    message_offset_[uz(e) + 1] =
        message_offset_[uz(e)] + num_classes_[uz(first_[uz(e)])] + num_classes_[uz(second_[uz(e)])];
}

void ReweightedBp::uniform_messages(std::span<double> messages) const {
  assert(static_cast<std::int64_t>(messages.size()) == num_message_entries());
  for (int e = 0; e < num_edges(); ++e) {
    const int k1 = num_classes_[uz(first_[uz(e)])];
    const int k2 = num_classes_[uz(second_[uz(e)])];
    double* m = messages.data() + message_offset_[uz(e)];
    std::fill(m, m + k1, -std::log(static_cast<double>(k1)));
    std::fill(m + k1, m + k1 + k2, -std::log(static_cast<double>(k2)));
  }
}

std::vector<double> ReweightedBp::edge_tables(std::span<const double> pairwise) const {
  std::vector<double> psi(pairwise.size());
  for (int e = 0; e < num_edges(); ++e) {
    const auto ue = uz(e);
    const int cells = num_classes_[uz(first_[ue])] * num_classes_[uz(second_[ue])];
    const double inv_rho = 1.0 / rho_[ue];
    const double* t = pairwise.data() + pairwise_offset_[ue];
    double* p = psi.data() + pairwise_offset_[ue];
    double mx = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < cells; ++c) mx = std::max(mx, t[c] * inv_rho);
    for (int c = 0; c < cells; ++c) p[c] = std::exp(t[c] * inv_rho - mx);
  }
  return psi;
}

ReweightedBpResult ReweightedBp::solve(std::span<const double> unary, std::span<const double> pairwise,
                                       const ReweightedBpOptions& options, std::span<double> messages,
                                       std::span<double> node_beliefs, std::span<double> edge_beliefs) const {
  const std::vector<double> psi = edge_tables(pairwise);
  return solve(unary, pairwise, psi, options, messages, node_beliefs, edge_beliefs);
}

ReweightedBpResult ReweightedBp::solve(std::span<const double> unary, std::span<const double> pairwise,
                                       std::span<const double> tables, const ReweightedBpOptions& options,
                                       std::span<double> messages, std::span<double> node_beliefs,
                                       std::span<double> edge_beliefs) const {
  assert(static_cast<std::int64_t>(messages.size()) == num_message_entries());
  assert(node_beliefs.size() == unary.size() && edge_beliefs.size() == pairwise.size());
  assert(tables.size() == pairwise.size());
  const int n = num_nodes();
  const int m = num_edges();

  // B_t(x) = theta_t(x) + sum_{e at t} rho_e log m_{e->t}(x), into `out`.
  const auto node_log_belief = [&](int t, double* out) {
    const int k = num_classes_[uz(t)];
    const double* th = unary.data() + unary_offset_[uz(t)];
    std::copy(th, th + k, out);
    for (int q = incidence_offset_[uz(t)]; q < incidence_offset_[uz(t) + 1]; ++q) {
      const int e = incidence_[uz(q)] >> 1;
      const bool second = (incidence_[uz(q)] & 1) != 0;
      const double* in = messages.data() + message_offset_[uz(e)] + (second ? num_classes_[uz(first_[uz(e)])] : 0);
      const double r = rho_[uz(e)];
      for (int x = 0; x < k; ++x) out[x] += r * in[x];
    }
  };
  // u = exp(v - max v) for v = b - in (a belief without one message); returns max v.
  const auto exp_shifted = [](const double* b, const double* in, int k, double* u) {
    double mx = -std::numeric_limits<double>::infinity();
    for (int x = 0; x < k; ++x) mx = std::max(mx, u[x] = b[x] - in[x]);
    for (int x = 0; x < k; ++x) u[x] = std::exp(u[x] - mx);
    return mx;
  };

  std::vector<double> belief(uz(max_classes_));
  std::vector<double> u(uz(max_classes_));
  std::vector<double> fresh(uz(max_classes_));
  std::vector<double> prob(uz(max_classes_));
  ReweightedBpResult result;
  result.converged = m == 0;
  for (int sweep = 1; sweep <= options.max_iterations && m > 0; ++sweep) {
    double change = 0.0;
    for (int t = 0; t < n; ++t) {
      const int kt = num_classes_[uz(t)];
      if (incidence_offset_[uz(t)] == incidence_offset_[uz(t) + 1]) continue;
      node_log_belief(t, belief.data());
      for (int q = incidence_offset_[uz(t)]; q < incidence_offset_[uz(t) + 1]; ++q) {
        const int e = incidence_[uz(q)] >> 1;
        const bool t_second = (incidence_[uz(q)] & 1) != 0;
        const int k1 = num_classes_[uz(first_[uz(e)])];
        const int ks = t_second ? k1 : num_classes_[uz(second_[uz(e)])];
        double* base = messages.data() + message_offset_[uz(e)];
        const double* in = t_second ? base + k1 : base;  // m_{s->t}
        double* out = t_second ? base : base + k1;       // m_{t->s}
        exp_shifted(belief.data(), in, kt, u.data());
        const double* p = tables.data() + pairwise_offset_[uz(e)];
        double total = 0.0;
        for (int y = 0; y < ks; ++y) {
          double acc = 0.0;
          if (t_second) {
            for (int x = 0; x < kt; ++x) acc += p[y + k1 * x] * u[uz(x)];
          } else {
            const double* col = p + k1 * y;
            for (int x = 0; x < kt; ++x) acc += col[x] * u[uz(x)];
          }
          prob[uz(y)] = acc;
          total += acc;
        }
        if (total > 0.0 && std::isfinite(total)) {
          const double inv = 1.0 / total;
          for (int y = 0; y < ks; ++y) {
            prob[uz(y)] *= inv;
            fresh[uz(y)] = prob[uz(y)] > 0.0 ? std::max(std::log(prob[uz(y)]), kLogMessageFloor) : kLogMessageFloor;
          }
        } else {
          // Every product underflowed: the same sum in the log domain.
          const double* th = pairwise.data() + pairwise_offset_[uz(e)];
          const double inv_rho = 1.0 / rho_[uz(e)];
          std::vector<double> terms(uz(kt));
          for (int y = 0; y < ks; ++y) {
            for (int x = 0; x < kt; ++x)
              terms[uz(x)] = (t_second ? th[y + k1 * x] : th[x + k1 * y]) * inv_rho + belief[uz(x)] - in[x];
            fresh[uz(y)] = log_sum_exp(terms.data(), kt);
          }
          normalise(fresh.data(), ks);
          for (int y = 0; y < ks; ++y) prob[uz(y)] = std::exp(fresh[uz(y)]);
        }
        if (options.damping > 0.0) {
          for (int y = 0; y < ks; ++y) fresh[uz(y)] = (1.0 - options.damping) * fresh[uz(y)] + options.damping * out[y];
          normalise(fresh.data(), ks);
          for (int y = 0; y < ks; ++y) prob[uz(y)] = std::exp(fresh[uz(y)]);
        }
        for (int y = 0; y < ks; ++y) {
          // |p - p_old| <= |log p - log p_old| for probabilities, so only an
          // entry whose log changed by more than the largest change so far
          // can raise it.
          if (std::abs(fresh[uz(y)] - out[y]) > change)
            change = std::max(change, std::abs(prob[uz(y)] - std::exp(out[y])));
          out[y] = fresh[uz(y)];
        }
      }
    }
    result.iterations = sweep;
    result.last_change = change;
    if (change <= options.tolerance) {
      result.converged = true;
      break;
    }
  }

  // Beliefs and F_rho from the final messages.
  std::vector<double> log_node(unary.size());
  double value = 0.0;
  for (int t = 0; t < n; ++t) {
    const int k = num_classes_[uz(t)];
    double* b = log_node.data() + unary_offset_[uz(t)];
    node_log_belief(t, b);
    const double z = log_sum_exp(b, k);
    const double* th = unary.data() + unary_offset_[uz(t)];
    double* mu = node_beliefs.data() + unary_offset_[uz(t)];
    for (int x = 0; x < k; ++x) {
      b[x] -= z;
      mu[x] = std::exp(b[x]);
      value += mu[x] * (th[x] - b[x]);  // <mu_t, theta_t> + H(mu_t)
    }
  }
  std::vector<double> u2(uz(max_classes_));
  std::vector<double> log_edge(uz(max_classes_) * uz(max_classes_));
  for (int e = 0; e < m; ++e) {
    const int i = first_[uz(e)];
    const int j = second_[uz(e)];
    const int k1 = num_classes_[uz(i)];
    const int k2 = num_classes_[uz(j)];
    const double r = rho_[uz(e)];
    const double* to_first = messages.data() + message_offset_[uz(e)];
    const double* to_second = to_first + k1;
    const double* th = pairwise.data() + pairwise_offset_[uz(e)];
    const double* p = tables.data() + pairwise_offset_[uz(e)];
    // mu_e ~ exp(theta_e / rho_e) exp(B_i - log m_{j->i}) exp(B_j - log m_{i->j});
    // log_node holds the normalised log beliefs, whose constants cancel here.
    const double* bi = log_node.data() + unary_offset_[uz(i)];
    const double* bj = log_node.data() + unary_offset_[uz(j)];
    const double s1 = exp_shifted(bi, to_first, k1, u.data());
    const double s2 = exp_shifted(bj, to_second, k2, u2.data());
    double z = 0.0;
    double* mu = edge_beliefs.data() + pairwise_offset_[uz(e)];
    for (int b = 0; b < k2; ++b)
      for (int a = 0; a < k1; ++a) z += mu[a + k1 * b] = p[a + k1 * b] * u[uz(a)] * u2[uz(b)];
    // The log of each entry, without an exponential per entry: log psi is
    // theta / rho up to the table's shift, which cancels with log z's.
    double shift = 0.0;
    if (z > 0.0 && std::isfinite(z)) {
      double mx = -std::numeric_limits<double>::infinity();
      for (int c = 0; c < k1 * k2; ++c) mx = std::max(mx, th[c] / r);
      shift = mx + std::log(z);
      const double inv = 1.0 / z;
      for (int c = 0; c < k1 * k2; ++c) mu[c] *= inv;
    } else {
      // Every product underflowed: normalise in the log domain.
      for (int b = 0; b < k2; ++b)
        for (int a = 0; a < k1; ++a)
          log_edge[uz(a + k1 * b)] = th[a + k1 * b] / r + (bi[a] - to_first[a] - s1) + (bj[b] - to_second[b] - s2);
      shift = log_sum_exp(log_edge.data(), k1 * k2);
      for (int c = 0; c < k1 * k2; ++c) mu[c] = std::exp(log_edge[uz(c)] - shift);
    }
    for (int b = 0; b < k2; ++b)
      for (int a = 0; a < k1; ++a) {
        const double pe = mu[a + k1 * b];
        if (pe == 0.0) continue;
        const double lb = th[a + k1 * b] / r + (bi[a] - to_first[a] - s1) + (bj[b] - to_second[b] - s2) - shift;
        // <mu_e, theta_e> - rho_e I_e(mu_e), I_e against the node beliefs.
        value += pe * (th[a + k1 * b] - r * (lb - bi[a] - bj[b]));
      }
  }
  result.log_z = value;
  return result;
}

// P(e in T) is the effective resistance R(s, t) = x_ss + x_tt - 2 x_st with
// x the inverse of the component's Laplacian with one node grounded (its row
// and column removed, its entries of x zero); parallel edges count as
// parallel resistors.
std::vector<double> uniform_spanning_tree_appearance(int num_nodes, std::span<const int> first,
                                                     std::span<const int> second) {
  const std::size_t m = first.size();
  std::vector<double> rho(m, 1.0);
  std::vector<int> component(uz(num_nodes));
  std::iota(component.begin(), component.end(), 0);
  const auto find = [&](int v) {
    while (component[uz(v)] != v) v = component[uz(v)] = component[uz(component[uz(v)])];
    return v;
  };
  for (std::size_t e = 0; e < m; ++e) component[uz(find(first[e]))] = find(second[e]);

  std::vector<int> local(uz(num_nodes), -1);
  std::vector<int> members;
  std::vector<std::size_t> edges;
  std::vector<bool> done(uz(num_nodes), false);
  for (int root = 0; root < num_nodes; ++root) {
    const int c = find(root);
    if (done[uz(c)]) continue;
    done[uz(c)] = true;
    members.clear();
    for (int v = 0; v < num_nodes; ++v)
      if (find(v) == c) {
        local[uz(v)] = static_cast<int>(members.size());
        members.push_back(v);
      }
    edges.clear();
    for (std::size_t e = 0; e < m; ++e)
      if (find(first[e]) == c) edges.push_back(e);
    // A component with as many edges as a tree needs is a tree: every edge
    // is in its only spanning tree.
    if (edges.size() + 1 == members.size()) continue;
    // Laplacian without the last member (grounded).
    const int size = static_cast<int>(members.size()) - 1;
    Eigen::MatrixXd lap = Eigen::MatrixXd::Zero(size, size);
    for (std::size_t e : edges) {
      const int s = local[uz(first[e])];
      const int t = local[uz(second[e])];
      if (s < size) lap(s, s) += 1.0;
      if (t < size) lap(t, t) += 1.0;
      if (s < size && t < size) {
        lap(s, t) -= 1.0;
        lap(t, s) -= 1.0;
      }
    }
    const Eigen::MatrixXd x = lap.llt().solve(Eigen::MatrixXd::Identity(size, size));
    for (std::size_t e : edges) {
      const int s = local[uz(first[e])];
      const int t = local[uz(second[e])];
      const double xss = s < size ? x(s, s) : 0.0;
      const double xtt = t < size ? x(t, t) : 0.0;
      const double xst = s < size && t < size ? x(s, t) : 0.0;
      // In (0, 1] exactly; clamped against round-off.
      rho[e] = std::clamp(xss + xtt - 2.0 * xst, 1e-12, 1.0);
    }
  }
  return rho;
}

}  // namespace pgm::detail
