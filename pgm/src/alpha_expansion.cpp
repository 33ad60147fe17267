#include "pgm/alpha_expansion.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "detail/binary_cut.hpp"
#include "detail/pairwise_energy.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm {

void AlphaExpansion::Options::validate() const {
  if (max_sweeps < 1) {
    throw OptionsError("alpha-expansion: max_sweeps must be at least 1, got " +
                       std::to_string(max_sweeps));
  }
}

AlphaExpansion::AlphaExpansion(Options options) : options_(std::move(options)) {
  options_.validate();
}

GraphCutResult AlphaExpansion::run(const FactorGraph& graph) const {
  const auto start = std::chrono::steady_clock::now();
  const PairwiseModel model = PairwiseModel::from(graph);
  const detail::PairwiseEnergy energy(model);
  const int n = model.num_variables();
  const auto& edges = model.edges();

  GraphCutResult result;
  std::vector<int> x = energy.unary_argmin();
  double current = energy.finite_energy(x);
  std::vector<int> node(static_cast<std::size_t>(n), -1);
  std::vector<int> labels;
  std::vector<int> candidate;

  for (int sweep = 1; sweep <= options_.max_sweeps; ++sweep) {
    const double sweep_start = current;
    bool improved = false;
    for (int alpha = 0; alpha < model.max_cardinality(); ++alpha) {
      // Binary variable per variable that can still move to alpha:
      // 0 keeps the current label, 1 switches to alpha.
      int num_nodes = 0;
      for (int v = 0; v < n; ++v) {
        const auto vi = static_cast<std::size_t>(v);
        node[vi] = (model.cardinality(v) > alpha && x[vi] != alpha) ? num_nodes++ : -1;
      }
      if (num_nodes == 0) continue;
      detail::BinaryCut cut(num_nodes);
      for (int v = 0; v < n; ++v) {
        const int k = node[static_cast<std::size_t>(v)];
        if (k >= 0) cut.add_unary(k, energy.unary(v)[x[static_cast<std::size_t>(v)]], energy.unary(v)[alpha]);
      }
      for (int e = 0; e < model.num_edges(); ++e) {
        const auto& ed = edges[static_cast<std::size_t>(e)];
        const int xi = x[static_cast<std::size_t>(ed.i)];
        const int xj = x[static_cast<std::size_t>(ed.j)];
        const int ni = node[static_cast<std::size_t>(ed.i)];
        const int nj = node[static_cast<std::size_t>(ed.j)];
        if (ni >= 0 && nj >= 0) {
          const double e00 = energy.pair(e, xi, xj);
          const double e01 = energy.pair(e, xi, alpha);
          const double e10 = energy.pair(e, alpha, xj);
          const double e11 = energy.pair(e, alpha, alpha);
          if (e00 + e11 > e01 + e10 && options_.non_submodular == NonSubmodular::kReject) {
            throw ModelError("alpha-expansion: the move to label " + std::to_string(alpha) +
                             " is not submodular on edge " + std::to_string(e) + " (variables " +
                             std::to_string(ed.i) + ", " + std::to_string(ed.j) +
                             "); the pairwise term is not a metric");
          }
          const double raised =
              cut.add_pairwise(ni, nj, e00, e01, e10, e11, detail::BinaryCut::Keep::k00);
          if (raised > 0.0) {
            ++result.truncated_terms;
            result.max_truncation = std::max(result.max_truncation, raised);
          }
        } else if (ni >= 0) {
          cut.add_unary(ni, energy.pair(e, xi, xj), energy.pair(e, alpha, xj));
        } else if (nj >= 0) {
          cut.add_unary(nj, energy.pair(e, xi, xj), energy.pair(e, xi, alpha));
        }
      }
      cut.minimise(labels);
      ++result.cuts;
      candidate = x;
      for (int v = 0; v < n; ++v) {
        const int k = node[static_cast<std::size_t>(v)];
        if (k >= 0 && labels[static_cast<std::size_t>(k)] == 1) candidate[static_cast<std::size_t>(v)] = alpha;
      }
      const double value = energy.finite_energy(candidate);
      // Accept only strict decreases of the true (hard-cost) energy, so that
      // truncated moves can never make things worse and the loop terminates.
      if (value < current - 1e-12 * (1.0 + std::abs(current))) {
        x.swap(candidate);
        current = value;
        improved = true;
      }
    }
    result.iterations = sweep;
    result.last_change = sweep_start - current;
    if (!improved) {
      result.converged = true;
      break;
    }
    if (options_.callback &&
        !options_.callback({sweep, result.last_change, model.energy(x)})) {
      break;
    }
  }
  result.assignment = std::move(x);
  result.energy = model.energy(result.assignment);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace pgm
