#pragma once
// Energy-domain copy of a PairwiseModel shared by the pairwise MAP solvers
// (TRW-S, graph cuts). Energies are minus log-potentials; a zero potential
// (+infinity energy) is replaced by a finite `hard` cost that exceeds the
// spread of all finite energies, so that minimising the finite stand-in first
// minimises the number of violated hard constraints and then the energy.
// Every edge table is kept once, edge e's at Edge::offset / 2 (the model's
// transposes are left out).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "pgm/pairwise_model.hpp"

namespace pgm::detail {

class PairwiseEnergy {
 public:
  /// Empty; assign() a model before use.
  PairwiseEnergy() = default;
  explicit PairwiseEnergy(const PairwiseModel& model) { assign(model); }

  /// The energies of `model` (which must outlive their use), reusing the
  /// capacity of the buffers.
  void assign(const PairwiseModel& model) {
    model_ = &model;
    const int n = model.num_variables();
    unary_offset_.assign(static_cast<std::size_t>(n) + 1, 0);
    for (int v = 0; v < n; ++v) {
      unary_offset_[static_cast<std::size_t>(v) + 1] =
          unary_offset_[static_cast<std::size_t>(v)] + model.cardinality(v);
    }
    unary_.resize(static_cast<std::size_t>(unary_offset_.back()));
    pair_.resize(model.pairwise().size() / 2);
    // The largest finite energy difference any two labellings can have is at
    // most twice the sum of the largest finite magnitudes of all terms.
    double spread = 0.0;
    for (int v = 0; v < n; ++v) {
      const auto u = model.unary(v);
      double m = 0.0;
      for (std::size_t a = 0; a < u.size(); ++a) {
        if (std::isfinite(u[a])) m = std::max(m, std::abs(u[a]));
      }
      spread += m;
    }
    for (int e = 0; e < model.num_edges(); ++e) {
      const auto& ed = model.edges()[static_cast<std::size_t>(e)];
      const auto size = static_cast<std::int64_t>(model.cardinality(ed.i)) * model.cardinality(ed.j);
      double m = 0.0;
      for (std::int64_t k = 0; k < size; ++k) {
        const double x = model.pairwise()[static_cast<std::size_t>(ed.offset + k)];
        if (std::isfinite(x)) m = std::max(m, std::abs(x));
      }
      spread += m;
    }
    hard_ = 1.0 + 2.0 * spread;
    for (int v = 0; v < n; ++v) {
      const auto u = model.unary(v);
      double* dst = unary_.data() + unary_offset_[static_cast<std::size_t>(v)];
      for (std::size_t a = 0; a < u.size(); ++a) dst[a] = to_energy(u[a]);
    }
    for (const auto& ed : model.edges()) {
      const auto size = static_cast<std::int64_t>(model.cardinality(ed.i)) * model.cardinality(ed.j);
      const double* src = model.pairwise().data() + ed.offset;
      double* dst = pair_.data() + (ed.offset >> 1);
      for (std::int64_t k = 0; k < size; ++k) dst[k] = to_energy(src[k]);
    }
  }

  const PairwiseModel& model() const { return *model_; }
  /// Finite cost standing for a zero potential.
  double hard() const { return hard_; }
  /// Unary energies of `v` (stand-in for +infinity where the potential is 0).
  const double* unary(int v) const { return unary_.data() + unary_offset_[static_cast<std::size_t>(v)]; }
  /// Pairwise energy table of edge `e`, entry (a, b) at a + Ki * b.
  const double* pair(int e) const { return pair_.data() + (model_->edges()[static_cast<std::size_t>(e)].offset >> 1); }
  double pair(int e, int a, int b) const {
    const auto& ed = model_->edges()[static_cast<std::size_t>(e)];
    return pair_[static_cast<std::size_t>((ed.offset >> 1) + a + model_->cardinality(ed.i) * b)];
  }
  /// Pairwise energy table of the edge whose Edge::offset is `offset` (an
  /// incidence gives it without a look-up of the edge: Incidence::table, less
  /// K_i K_j when the incidence is the edge's j side).
  const double* compact(std::int64_t offset) const { return pair_.data() + (offset >> 1); }
  /// The labelling that minimises every unary energy on its own.
  std::vector<int> unary_argmin() const {
    std::vector<int> x;
    unary_argmin(x);
    return x;
  }
  /// The same into `x` (resized).
  void unary_argmin(std::vector<int>& x) const {
    x.resize(static_cast<std::size_t>(model_->num_variables()));
    for (int v = 0; v < model_->num_variables(); ++v) {
      const double* u = unary(v);
      x[static_cast<std::size_t>(v)] = static_cast<int>(std::min_element(u, u + model_->cardinality(v)) - u);
    }
  }
  /// Energy of `x` with hard costs in place of +infinity (constant excluded).
  double finite_energy(const std::vector<int>& x) const {
    double s = 0.0;
    for (int v = 0; v < model_->num_variables(); ++v) s += unary(v)[x[static_cast<std::size_t>(v)]];
    for (int e = 0; e < model_->num_edges(); ++e) {
      const auto& ed = model_->edges()[static_cast<std::size_t>(e)];
      s += pair(e, x[static_cast<std::size_t>(ed.i)], x[static_cast<std::size_t>(ed.j)]);
    }
    return s;
  }

 private:
  double to_energy(double log_potential) const {
    return log_potential == -std::numeric_limits<double>::infinity() ? hard_ : -log_potential;
  }

  const PairwiseModel* model_ = nullptr;
  std::vector<std::int64_t> unary_offset_;
  std::vector<double> unary_;
  std::vector<double> pair_;
  double hard_ = 1.0;
};

}  // namespace pgm::detail
