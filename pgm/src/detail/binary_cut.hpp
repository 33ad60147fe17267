#pragma once
// Minimisation of a binary pairwise energy by one s-t minimum cut
// (Kolmogorov & Zabih 2004 construction) with the max-flow algorithm of
// Boykov & Kolmogorov 2004, step for step as Boost.Graph's
// boykov_kolmogorov_max_flow runs it (same arc order, same queues, so the same
// flow and cut), on a CSR graph held by the object: a BinaryCut that is
// reset() and minimised again allocates nothing once its buffers have grown to
// the size of the cut. Label 0 is the source side, label 1 the sink side. Terms that violate submodularity are truncated (Rother et al. 2005):
// an off-diagonal entry is raised until E(0,0) + E(1,1) = E(0,1) + E(1,0).
// Raising never lowers any entry, so the truncated energy is an upper bound of
// the true one that agrees with it wherever no term was raised.

#include <cmath>
#include <cstdint>
#include <vector>

namespace pgm::detail {

/// Relative rounding tolerance of the submodularity test: a term whose
/// E(0,0) + E(1,1) - E(0,1) - E(1,0) is at most this times the sum of the
/// four magnitudes is submodular up to the rounding of its entries (a metric
/// such as w * min(|a - b|, T) computes V(a,b) and V(a,c) + V(c,b) with
/// different roundings, off by a few 1e-16).
constexpr double kSubmodularTolerance = 1e-12;

/// The excess E(0,0) + E(1,1) - E(0,1) - E(1,0) of a binary term beyond the
/// rounding tolerance above; 0 for a submodular term.
inline double submodularity_excess(double e00, double e01, double e10, double e11) {
  const double excess = e00 + e11 - e01 - e10;
  const double scale = std::abs(e00) + std::abs(e01) + std::abs(e10) + std::abs(e11);
  return excess > kSubmodularTolerance * scale ? excess : 0.0;
}

class BinaryCut {
 public:
  /// Which configuration of a pair must keep its energy when the pair is
  /// truncated: the one the current labelling uses, or none.
  enum class Keep { kNone = -1, k00 = 0, k01 = 1, k10 = 2, k11 = 3 };

  BinaryCut() = default;
  explicit BinaryCut(int num_nodes) { reset(num_nodes); }

  /// An empty energy of `num_nodes` binary variables, in the capacity of the
  /// buffers held.
  void reset(int num_nodes);
  /// Grows the buffers to what a cut of up to `num_nodes` nodes and
  /// `num_pairs` pairwise terms needs, so that such cuts allocate nothing
  /// whatever their content.
  void reserve(int num_nodes, int num_pairs);

  int num_nodes() const { return static_cast<int>(unary_.size()); }
  /// Adds e0 for x_v = 0 and e1 for x_v = 1 (finite values).
  void add_unary(int v, double e0, double e1);
  /// Adds E(x_i, x_j) with e00 = E(0,0), e01 = E(0,1), ... (finite values,
  /// i != j). Returns by how much an off-diagonal entry was raised (0 when
  /// the term is submodular up to kSubmodularTolerance; such a term's
  /// excess of a few roundings is dropped).
  double add_pairwise(int i, int j, double e00, double e01, double e10, double e11, Keep keep = Keep::kNone);
  void add_constant(double c) { constant_ += c; }

  /// Labels (0/1) of a minimiser of the (truncated) energy; returns its value.
  double minimise(std::vector<int>& labels);

 private:
  struct Arc {
    int i;
    int j;
    double capacity;  // paid when x_i = 0 and x_j = 1
  };
  // Search trees of the max-flow: the source tree (Boost's black), the sink
  // tree (white), no tree (gray).
  enum Tree : char { kFree, kSourceTree, kSinkTree };

  void build_graph();
  double max_flow();
  void augment_direct_paths();
  int grow();  // the arc joining the two trees, or -1
  void augment(int e);
  void adopt();
  int next_active_node();
  void add_active_node(int v);
  void finish_node(int v);
  bool has_source_connect(int v);
  bool has_sink_connect(int v);
  bool is_closer_to_terminal(int p, int q) const {
    return time_[static_cast<std::size_t>(q)] <= time_[static_cast<std::size_t>(p)] &&
           dist_[static_cast<std::size_t>(q)] > dist_[static_cast<std::size_t>(p)] + 1;
  }
  void set_parent(int v, int e) {
    parent_[static_cast<std::size_t>(v)] = e;
    has_parent_[static_cast<std::size_t>(v)] = 1;
  }

  std::vector<double> unary_;  // cost of x_v = 1 minus cost of x_v = 0
  std::vector<Arc> arcs_;
  double constant_ = 0.0;

  // The flow graph: vertices 0..n-1, source n, sink n + 1; the out-arcs of
  // vertex v at first_[v] .. first_[v + 1] in the order they were added.
  int source_ = 0;
  int sink_ = 0;
  std::vector<int> first_;
  std::vector<int> tail_, head_, reverse_;
  std::vector<double> residual_;
  std::vector<int> sequence_tail_, sequence_head_, position_;  // arcs in the order added
  std::vector<int> cursor_;
  std::vector<double> sequence_capacity_;
  // Max-flow state per vertex.
  std::vector<Tree> tree_;
  std::vector<int> parent_;  // arc from the parent (source tree) or to it (sink tree)
  std::vector<char> has_parent_, in_active_;
  std::vector<long> dist_, time_;
  // FIFO rings (a vertex is at most once in each) and the orphan stack.
  std::vector<int> active_, child_orphans_, orphans_;
  std::size_t active_head_ = 0, active_size_ = 0;
  std::size_t child_head_ = 0, child_size_ = 0;
  double flow_ = 0.0;
  long clock_ = 1;
  int last_grow_vertex_ = -1;
  int last_grow_arc_ = 0;
};

}  // namespace pgm::detail
