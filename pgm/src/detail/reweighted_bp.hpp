#pragma once
// Sum-product message passing on a pairwise graph with an appearance weight
// rho_e in (0, 1] per edge: tree-reweighted belief propagation (Wainwright,
// Jaakkola and Willsky 2005, "A new class of upper bounds on the log
// partition function", IEEE Trans. Inf. Theory 51(7)). In the log domain,
// with B_t(x) = theta_t(x) + sum_{e at t} rho_e log m_{e->t}(x), the message
// from t to s along the edge e = (s, t) is
//
//   log m_{t->s}(x_s) = log sum_{x_t} exp(theta_e(x_s, x_t) / rho_e + B_t(x_t) - log m_{s->t}(x_t)) + const,
//
// node beliefs are mu_t ~ exp(B_t) and edge beliefs
// mu_e(x_s, x_t) ~ exp(theta_e / rho_e + B_s - log m_{t->s} + B_t - log m_{s->t}).
// With rho_e = 1 on every edge this is ordinary loopy BP and its fixed points
// are those of the Bethe free energy (Yedidia, Freeman and Weiss 2005).
//
// A fixed point is a stationary point, over the locally consistent beliefs
// mu, of
//
//   F_rho(mu) = sum_i <mu_i, theta_i> + sum_e <mu_e, theta_e>
//               + sum_i H(mu_i) - sum_e rho_e I_e(mu_e)
//
// (H entropy, I_e the mutual information of the edge belief): for rho = 1
// the Bethe estimate of log Z; for rho in the spanning-tree polytope of the
// graph F_rho is concave, the fixed point its maximiser and the maximum a
// convex upper bound on log Z (TRW). Either way d F_rho / d theta at a fixed
// point is mu. `log_z` of the result is F_rho at the final beliefs.
//
// Messages are stored in the log domain, each normalised to sum 1 on the
// probability scale and floored at kLogMessageFloor, so that every quantity
// stays finite; they are read as the start point and left at the last
// iteration's values, so a caller can warm-start a later run at nearby
// potentials. All log-potentials must be finite.

#include <cstdint>
#include <span>
#include <vector>

namespace pgm::detail {

/// Smallest log message entry (relative to a sum of 1): e^-700 ~ 1e-304.
inline constexpr double kLogMessageFloor = -700.0;

struct ReweightedBpOptions {
  /// Sweeps at most (>= 1); a sweep visits the nodes in index order and sends
  /// every message out of each node from the latest incoming ones.
  int max_iterations = 200;
  /// Converged when a sweep changes no normalised message entry by more than
  /// this (probability scale, > 0).
  double tolerance = 1e-8;
  /// Weight of the old message, in [0, 1): log m = (1 - d) log m_new + d log m_old,
  /// then renormalised (geometric damping).
  double damping = 0.0;
};

struct ReweightedBpResult {
  double log_z = 0.0;  // F_rho at the final beliefs
  int iterations = 0;  // sweeps run
  bool converged = false;
  double last_change = 0.0;  // largest message change of the last sweep
};

/// The structure of one pairwise graph (fixed while the potentials change)
/// and the message passing on it.
class ReweightedBp {
 public:
  /// Node i has num_classes[i] >= 1 labels, its log-potentials at
  /// unary_offset[i] .. + num_classes[i] of the unary span. Edge e joins
  /// first[e] != second[e], its table entry (a, b) (a the label of first, b
  /// of second) at pairwise_offset[e] + a + num_classes[first[e]] * b of the
  /// pairwise span, with appearance weight rho[e] in (0, 1].
  ReweightedBp(std::vector<int> num_classes, std::vector<std::int64_t> unary_offset, std::vector<int> first,
               std::vector<int> second, std::vector<std::int64_t> pairwise_offset, std::vector<double> rho);

  int num_nodes() const { return static_cast<int>(num_classes_.size()); }
  int num_edges() const { return static_cast<int>(first_.size()); }
  /// Log message entries of the graph (both directions of every edge).
  std::int64_t num_message_entries() const { return message_offset_.back(); }
  std::span<const double> rho() const { return rho_; }

  /// Writes the uniform messages (the cold start) into `messages`.
  void uniform_messages(std::span<double> messages) const;

  /// Runs from `messages` (num_message_entries(): uniform_messages() or a
  /// previous run's) at the log-potentials `unary` and `pairwise` (layouts of
  /// the constructor), leaves the last messages in `messages` and the
  /// normalised beliefs in `node_beliefs` (unary layout) and `edge_beliefs`
  /// (pairwise layout). Allocates scratch space of the size of the
  /// potentials.
  ReweightedBpResult solve(std::span<const double> unary, std::span<const double> pairwise,
                           const ReweightedBpOptions& options, std::span<double> messages,
                           std::span<double> node_beliefs, std::span<double> edge_beliefs) const;
  /// The same with the tables of edge_tables(pairwise) given, for several
  /// runs at the same pairwise potentials.
  ReweightedBpResult solve(std::span<const double> unary, std::span<const double> pairwise,
                           std::span<const double> tables, const ReweightedBpOptions& options,
                           std::span<double> messages, std::span<double> node_beliefs,
                           std::span<double> edge_beliefs) const;
  /// exp(theta_e / rho_e - max_e) per entry of the pairwise layout: what the
  /// messages multiply, so that a message costs K exponentials, not K^2.
  std::vector<double> edge_tables(std::span<const double> pairwise) const;

 private:
  std::vector<int> num_classes_;
  std::vector<std::int64_t> unary_offset_;
  std::vector<int> first_;
  std::vector<int> second_;
  std::vector<std::int64_t> pairwise_offset_;
  std::vector<double> rho_;
  std::vector<int> incidence_offset_;         // num_nodes + 1, into incidence_
  std::vector<int> incidence_;                // 2 e where the node is first[e], 2 e + 1 where it is second[e]
  std::vector<std::int64_t> message_offset_;  // num_edges + 1: edge e's message to first[e] at [o, o + K_first),
                                              // to second[e] at [o + K_first, o + K_first + K_second)
  int max_classes_ = 0;
};

/// Edge weights of TRW from the uniform distribution over the spanning trees
/// of each connected component: rho_e = P(e in T), which by Kirchhoff's
/// theorem is the effective resistance between e's endpoints with a unit
/// resistor on every edge. A point of the relative interior of the
/// spanning-tree polytope; 1 on bridges (every edge of a forest), (n - 1) / n
/// on a cycle of n nodes, 2 / n on the complete graph. Dense linear algebra
/// per component: O(n^3) time, O(n^2) memory.
std::vector<double> uniform_spanning_tree_appearance(int num_nodes, std::span<const int> first,
                                                     std::span<const int> second);

}  // namespace pgm::detail
