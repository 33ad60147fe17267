#pragma once
// Discrete factor graphs: the one substrate every inference algorithm of the
// library consumes.
//
// Conventions used everywhere in pgm:
//  - Variables and factors have dense 0-based indices in insertion order.
//  - Factor tables hold log-potentials. A log-potential of -infinity is a zero
//    potential (a hard constraint); +infinity and NaN are rejected.
//  - Table index order: the FIRST variable of a factor's scope changes fastest
//    (libDAI's order). For a pairwise factor on (i, j) the table is therefore
//    the column-major Ki x Kj matrix, entry (a, b) at a + Ki * b.
//  - The log-score of an assignment is the sum of its factors' log-potentials;
//    its energy is minus the log-score. MAP minimises the energy.

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "pgm/errors.hpp"

namespace pgm {

using VarIndex = std::int32_t;
using FactorIndex = std::int32_t;

/// One label per variable, each in [0, cardinality).
using Assignment = std::vector<int>;

/// Observed variables and their labels.
using Evidence = std::vector<std::pair<VarIndex, int>>;

/// Where a factor touches a variable: the factor and the variable's position
/// in that factor's scope.
struct FactorSlot {
  FactorIndex factor;
  int position;
};

/// A table factor over an ordered scope of distinct variables.
class Factor {
 public:
  Factor(std::vector<VarIndex> scope, std::vector<int> cardinalities, Eigen::ArrayXd log_table);

  const std::vector<VarIndex>& scope() const { return scope_; }
  const std::vector<int>& cardinalities() const { return cardinalities_; }
  /// Log-potentials in the order documented at the top of this file.
  const Eigen::ArrayXd& log_table() const { return log_table_; }
  int arity() const { return static_cast<int>(scope_.size()); }
  std::size_t size() const { return static_cast<std::size_t>(log_table_.size()); }
  /// Step in the linear index when the variable at `position` grows by one.
  std::size_t stride(int position) const { return strides_[static_cast<std::size_t>(position)]; }

  /// Linear table index of the labels this factor's scope takes in `full`
  /// (an assignment of the whole graph).
  std::size_t index_of(const Assignment& full) const;
  /// Linear table index of `labels`, one per scope position.
  std::size_t index_of_local(std::span<const int> labels) const;
  /// Scope labels of a linear table index.
  std::vector<int> labels_of(std::size_t index) const;

 private:
  std::vector<VarIndex> scope_;
  std::vector<int> cardinalities_;
  std::vector<std::size_t> strides_;
  Eigen::ArrayXd log_table_;
};

class FactorGraph {
 public:
  FactorGraph() = default;

  /// Adds a variable with `cardinality` >= 1 labels; returns its index.
  VarIndex add_variable(int cardinality);
  /// Adds `count` variables of the same cardinality; returns the first index.
  VarIndex add_variables(int count, int cardinality);

  /// Adds a table factor. `scope` lists distinct existing variables (it may be
  /// empty: a constant); `log_table` has the product of their cardinalities
  /// entries in the documented order. Throws ModelError otherwise, or when an
  /// entry is NaN or +infinity.
  FactorIndex add_factor(std::vector<VarIndex> scope, Eigen::ArrayXd log_table);
  /// A factor on one variable.
  FactorIndex add_unary(VarIndex v, Eigen::ArrayXd log_potential);
  /// A factor on (i, j): rows are the labels of i, columns those of j.
  FactorIndex add_pairwise(VarIndex i, VarIndex j, const Eigen::MatrixXd& log_table);

  int num_variables() const { return static_cast<int>(cardinalities_.size()); }
  int num_factors() const { return static_cast<int>(factors_.size()); }
  int cardinality(VarIndex v) const { return cardinalities_[static_cast<std::size_t>(v)]; }
  const std::vector<int>& cardinalities() const { return cardinalities_; }
  const Factor& factor(FactorIndex f) const { return factors_[static_cast<std::size_t>(f)]; }
  const std::vector<Factor>& factors() const { return factors_; }
  /// The factors whose scope contains `v`, in insertion order.
  std::span<const FactorSlot> factors_of(VarIndex v) const { return adjacency_[static_cast<std::size_t>(v)]; }

  /// Largest factor arity (0 for a graph without factors).
  int max_arity() const { return max_arity_; }
  /// True when no factor has more than two variables.
  bool is_pairwise() const { return max_arity_ <= 2; }
  /// Number of labels of the largest variable (0 for an empty graph).
  int max_cardinality() const;

  /// Throws ModelError unless `a` has one label in range per variable.
  void check_assignment(const Assignment& a) const;
  /// Sum of log-potentials of `a` (-infinity when `a` violates a hard
  /// constraint). Checks `a`.
  double log_score(const Assignment& a) const;
  /// Minus the log-score (+infinity when `a` is impossible).
  double energy(const Assignment& a) const { return -log_score(a); }

  /// A copy in which every observed variable keeps its index but can only take
  /// its observed label (an indicator factor is added). Marginals of the copy
  /// are the conditionals given the evidence and its log Z is log of the
  /// unnormalised probability of the evidence. Throws ModelError on a bad
  /// index or label.
  FactorGraph clamped(const Evidence& evidence) const;

 private:
  std::vector<int> cardinalities_;
  std::vector<Factor> factors_;
  std::vector<std::vector<FactorSlot>> adjacency_;
  int max_arity_ = 0;
};

/// Product of cardinalities of `scope` in `graph` (the table size of a factor
/// on it). Throws ModelError on overflow past 2^40 entries.
std::size_t table_size(const FactorGraph& graph, std::span<const VarIndex> scope);

}  // namespace pgm
