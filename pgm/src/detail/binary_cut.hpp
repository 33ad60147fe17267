#pragma once
// Minimisation of a binary pairwise energy by one s-t minimum cut
// (Kolmogorov & Zabih 2004 construction) on Boost.Graph's
// boykov_kolmogorov_max_flow. Label 0 is the source side, label 1 the sink
// side. Terms that violate submodularity are truncated (Rother et al. 2005):
// an off-diagonal entry is raised until E(0,0) + E(1,1) = E(0,1) + E(1,0).
// Raising never lowers any entry, so the truncated energy is an upper bound of
// the true one that agrees with it wherever no term was raised.

#include <cmath>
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

  explicit BinaryCut(int num_nodes);

  int num_nodes() const { return static_cast<int>(unary_.size()); }
  /// Adds e0 for x_v = 0 and e1 for x_v = 1 (finite values).
  void add_unary(int v, double e0, double e1);
  /// Adds E(x_i, x_j) with e00 = E(0,0), e01 = E(0,1), ... (finite values,
  /// i != j). Returns by how much an off-diagonal entry was raised (0 when
  /// the term is submodular up to kSubmodularTolerance; such a term's
  /// excess of a few roundings is dropped).
  double add_pairwise(int i, int j, double e00, double e01, double e10, double e11,
                      Keep keep = Keep::kNone);
  void add_constant(double c) { constant_ += c; }

  /// Labels (0/1) of a minimiser of the (truncated) energy; returns its value.
  double minimise(std::vector<int>& labels) const;

 private:
  struct Arc {
    int i;
    int j;
    double capacity;  // paid when x_i = 0 and x_j = 1
  };
  std::vector<double> unary_;  // cost of x_v = 1 minus cost of x_v = 0
  std::vector<Arc> arcs_;
  double constant_ = 0.0;
};

}  // namespace pgm::detail
