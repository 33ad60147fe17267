#include "pgm/factor_graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pgm {

namespace {

constexpr std::size_t kMaxTableSize = std::size_t{1} << 40;

void check_log_table(const Eigen::ArrayXd& t) {
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    const double x = t[k];
    if (std::isnan(x)) {
      throw ModelError("factor table entry " + std::to_string(k) + " is NaN");
    }
    if (x == std::numeric_limits<double>::infinity()) {
      throw ModelError("factor table entry " + std::to_string(k) + " is +infinity (potentials must be finite or zero)");
    }
  }
}

}  // namespace

Factor::Factor(std::vector<VarIndex> scope, std::vector<int> cardinalities, Eigen::ArrayXd log_table)
    : scope_(std::move(scope)), cardinalities_(std::move(cardinalities)), log_table_(std::move(log_table)) {
  if (scope_.size() != cardinalities_.size()) {
    throw ModelError("factor scope and cardinalities differ in length");
  }
  strides_.resize(scope_.size());
  std::size_t stride = 1;
  for (std::size_t p = 0; p < scope_.size(); ++p) {
    if (cardinalities_[p] < 1) throw ModelError("factor variable cardinality below 1");
    strides_[p] = stride;
    stride *= static_cast<std::size_t>(cardinalities_[p]);
    if (stride > kMaxTableSize) throw ModelError("factor table too large");
  }
  if (static_cast<std::size_t>(log_table_.size()) != stride) {
    throw ModelError("factor table has " + std::to_string(log_table_.size()) + " entries, its scope needs " +
                     std::to_string(stride));
  }
  check_log_table(log_table_);
}

std::size_t Factor::index_of(const Assignment& full) const {
  std::size_t index = 0;
  for (std::size_t p = 0; p < scope_.size(); ++p) {
    index += strides_[p] * static_cast<std::size_t>(full[static_cast<std::size_t>(scope_[p])]);
  }
  return index;
}

std::size_t Factor::index_of_local(std::span<const int> labels) const {
  std::size_t index = 0;
  for (std::size_t p = 0; p < scope_.size(); ++p) {
    index += strides_[p] * static_cast<std::size_t>(labels[p]);
  }
  return index;
}

std::vector<int> Factor::labels_of(std::size_t index) const {
  std::vector<int> labels(scope_.size());
  for (std::size_t p = 0; p < scope_.size(); ++p) {
    const auto k = static_cast<std::size_t>(cardinalities_[p]);
    labels[p] = static_cast<int>(index % k);
    index /= k;
  }
  return labels;
}

VarIndex FactorGraph::add_variable(int cardinality) {
  if (cardinality < 1) {
    throw ModelError("variable cardinality must be at least 1, got " + std::to_string(cardinality));
  }
  cardinalities_.push_back(cardinality);
  adjacency_.emplace_back();
  return static_cast<VarIndex>(cardinalities_.size() - 1);
}

VarIndex FactorGraph::add_variables(int count, int cardinality) {
  if (count < 0) throw ModelError("negative variable count");
  const auto first = static_cast<VarIndex>(cardinalities_.size());
  for (int k = 0; k < count; ++k) add_variable(cardinality);
  return first;
}

FactorIndex FactorGraph::add_factor(std::vector<VarIndex> scope, Eigen::ArrayXd log_table) {
  std::vector<int> cards(scope.size());
  for (std::size_t p = 0; p < scope.size(); ++p) {
    const VarIndex v = scope[p];
    if (v < 0 || v >= num_variables()) {
      throw ModelError("factor refers to variable " + std::to_string(v) + ", the graph has " +
                       std::to_string(num_variables()));
    }
    for (std::size_t q = 0; q < p; ++q) {
      if (scope[q] == v) {
        throw ModelError("factor scope lists variable " + std::to_string(v) + " twice");
      }
    }
    cards[p] = cardinality(v);
  }
  const auto index = static_cast<FactorIndex>(factors_.size());
  factors_.emplace_back(scope, std::move(cards), std::move(log_table));
  for (std::size_t p = 0; p < scope.size(); ++p) {
    adjacency_[static_cast<std::size_t>(scope[p])].push_back({index, static_cast<int>(p)});
  }
  max_arity_ = std::max(max_arity_, static_cast<int>(scope.size()));
  return index;
}

FactorIndex FactorGraph::add_unary(VarIndex v, Eigen::ArrayXd log_potential) {
  return add_factor({v}, std::move(log_potential));
}

FactorIndex FactorGraph::add_pairwise(VarIndex i, VarIndex j, const Eigen::MatrixXd& log_table) {
  if (i < 0 || i >= num_variables() || j < 0 || j >= num_variables()) {
    throw ModelError("pairwise factor refers to a variable outside the graph");
  }
  if (log_table.rows() != cardinality(i) || log_table.cols() != cardinality(j)) {
    throw ModelError("pairwise table is " + std::to_string(log_table.rows()) + "x" + std::to_string(log_table.cols()) +
                     ", expected " + std::to_string(cardinality(i)) + "x" + std::to_string(cardinality(j)));
  }
  // Eigen matrices are column-major: the first variable already changes fastest.
  Eigen::ArrayXd flat = Eigen::Map<const Eigen::ArrayXd>(log_table.data(), log_table.size());
  return add_factor({i, j}, std::move(flat));
}

int FactorGraph::max_cardinality() const {
  int m = 0;
  for (int k : cardinalities_) m = std::max(m, k);
  return m;
}

void FactorGraph::check_assignment(const Assignment& a) const {
  if (a.size() != cardinalities_.size()) {
    throw ModelError("assignment has " + std::to_string(a.size()) + " labels, the graph has " +
                     std::to_string(cardinalities_.size()) + " variables");
  }
  for (std::size_t v = 0; v < a.size(); ++v) {
    if (a[v] < 0 || a[v] >= cardinalities_[v]) {
      throw ModelError("label " + std::to_string(a[v]) + " of variable " + std::to_string(v) + " is outside [0, " +
                       std::to_string(cardinalities_[v]) + ")");
    }
  }
}

double FactorGraph::log_score(const Assignment& a) const {
  check_assignment(a);
  double s = 0.0;
  for (const Factor& f : factors_) s += f.log_table()[static_cast<Eigen::Index>(f.index_of(a))];
  return s;
}

FactorGraph FactorGraph::clamped(const Evidence& evidence) const {
  FactorGraph g = *this;
  for (const auto& [v, label] : evidence) {
    if (v < 0 || v >= num_variables()) {
      throw ModelError("evidence names variable " + std::to_string(v) + ", the graph has " +
                       std::to_string(num_variables()));
    }
    if (label < 0 || label >= cardinality(v)) {
      throw ModelError("evidence label " + std::to_string(label) + " of variable " + std::to_string(v) +
                       " is outside [0, " + std::to_string(cardinality(v)) + ")");
    }
    Eigen::ArrayXd indicator = Eigen::ArrayXd::Constant(cardinality(v), -std::numeric_limits<double>::infinity());
    indicator[label] = 0.0;
    g.add_unary(v, std::move(indicator));
  }
  return g;
}

std::size_t table_size(const FactorGraph& graph, std::span<const VarIndex> scope) {
  std::size_t n = 1;
  for (VarIndex v : scope) {
    n *= static_cast<std::size_t>(graph.cardinality(v));
    if (n > kMaxTableSize) throw ModelError("table over the scope would be too large");
  }
  return n;
}

}  // namespace pgm
