#include "pgm/loopy_bp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "detail/lbp_general_engine.hpp"
#include "detail/lbp_pairwise_engine.hpp"
#include "detail/workspace.hpp"

namespace pgm {

std::string to_string(BpSchedule s) {
  switch (s) {
    case BpSchedule::kParallel: return "parallel";
    case BpSchedule::kSequential: return "sequential";
    case BpSchedule::kResidual: return "residual";
  }
  return "?";
}

BpSchedule parse_bp_schedule(std::string_view s) {
  if (s == "parallel") return BpSchedule::kParallel;
  if (s == "sequential") return BpSchedule::kSequential;
  if (s == "residual") return BpSchedule::kResidual;
  throw OptionsError("schedule: expected 'parallel', 'sequential' or 'residual', got '" + std::string(s) + "'");
}

std::string to_string(BpSemiring s) { return s == BpSemiring::kSumProduct ? "sum" : "max"; }

BpSemiring parse_bp_semiring(std::string_view s) {
  if (s == "sum") return BpSemiring::kSumProduct;
  if (s == "max") return BpSemiring::kMaxProduct;
  throw OptionsError("semiring: expected 'sum' or 'max', got '" + std::string(s) + "'");
}

void LoopyBpOptions::validate() const {
  if (!(damping >= 0.0 && damping < 1.0)) {
    throw OptionsError("damping must be in [0, 1), got " + std::to_string(damping));
  }
  if (!(tolerance >= 0.0) || std::isinf(tolerance)) {
    throw OptionsError("tolerance must be finite and >= 0, got " + std::to_string(tolerance));
  }
  if (max_iterations < 1) {
    throw OptionsError("max_iterations must be at least 1, got " + std::to_string(max_iterations));
  }
}

LoopyBp::LoopyBp(Options options) : options_(std::move(options)) { options_.validate(); }

// The solver picks an engine: the pairwise one (detail/lbp_pairwise_engine.hpp)
// when the fast path is on and the model fits it, the general one
// (detail/lbp_general_engine.hpp) otherwise.
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Which merged edge (and orientation) each pairwise factor of `graph` became.
struct EdgeOfFactor {
  int edge = -1;
  bool same_orientation = true;
};

std::vector<EdgeOfFactor> edges_of_factors(const FactorGraph& graph, const PairwiseModel& m) {
  std::unordered_map<std::uint64_t, int> of_pair;
  auto key = [](VarIndex a, VarIndex b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint64_t>(std::max(a, b));
  };
  for (int e = 0; e < m.num_edges(); ++e)
    of_pair.emplace(key(m.edges()[static_cast<std::size_t>(e)].i, m.edges()[static_cast<std::size_t>(e)].j), e);
  std::vector<EdgeOfFactor> r(static_cast<std::size_t>(graph.num_factors()));
  for (int f = 0; f < graph.num_factors(); ++f) {
    const Factor& fac = graph.factor(f);
    if (fac.arity() != 2) continue;
    const int e = of_pair.at(key(fac.scope()[0], fac.scope()[1]));
    r[static_cast<std::size_t>(f)] = {e, m.edges()[static_cast<std::size_t>(e)].i == fac.scope()[0]};
  }
  return r;
}

}  // namespace

template class SolverWorkspace<detail::BpBuffers>;

MarginalResult LoopyBp::solve_marginals(const PairwiseModel& model) const {
  Workspace workspace;
  return solve_marginals(model, workspace);
}

MapResult LoopyBp::solve_map(const PairwiseModel& model) const {
  Workspace workspace;
  return solve_map(model, workspace);
}

MarginalResult LoopyBp::solve_marginals(const PairwiseModel& model, Workspace& workspace) const {
  const auto t0 = Clock::now();
  if (!options_.pairwise_fast_path || !detail::pairwise_bp_fits(model)) {
    // to_factor_graph() lays out the unary factors first, then the edges.
    MarginalResult r = solve_marginals(model.to_factor_graph());
    r.factor_beliefs.erase(r.factor_beliefs.begin(), r.factor_beliefs.begin() + model.num_variables());
    r.factor_beliefs.resize(static_cast<std::size_t>(model.num_edges()));
    r.seconds = seconds_since(t0);
    return r;
  }
  const bool maxp = options_.semiring.value_or(BpSemiring::kSumProduct) == BpSemiring::kMaxProduct;
  MarginalResult r = detail::pairwise_bp_marginals(model, options_, maxp, detail::buffers_of(workspace));
  r.seconds = seconds_since(t0);
  return r;
}

MapResult LoopyBp::solve_map(const PairwiseModel& model, Workspace& workspace) const {
  const auto t0 = Clock::now();
  if (!options_.pairwise_fast_path || !detail::pairwise_bp_fits(model)) {
    MapResult r = solve_map(model.to_factor_graph());
    r.seconds = seconds_since(t0);
    return r;
  }
  const bool maxp = options_.semiring.value_or(BpSemiring::kMaxProduct) == BpSemiring::kMaxProduct;
  MapResult r = detail::pairwise_bp_map(model, options_, maxp, detail::buffers_of(workspace));
  r.energy = model.energy(r.assignment);
  r.seconds = seconds_since(t0);
  return r;
}

MarginalResult LoopyBp::solve_marginals(const FactorGraph& graph) const {
  const auto t0 = Clock::now();
  const bool maxp = options_.semiring.value_or(BpSemiring::kSumProduct) == BpSemiring::kMaxProduct;
  MarginalResult r;
  bool done = false;
  if (options_.pairwise_fast_path && graph.is_pairwise()) {
    const PairwiseModel m = PairwiseModel::from(graph);
    if (detail::pairwise_bp_fits(m)) {
      detail::BpBuffers buffers;
      MarginalResult pr = detail::pairwise_bp_marginals(m, options_, maxp, buffers);
      r = pr;
      // Factor beliefs in the graph's own factors and table order.
      const auto eof = edges_of_factors(graph, m);
      r.factor_beliefs.assign(static_cast<std::size_t>(graph.num_factors()), Eigen::ArrayXd());
      for (int f = 0; f < graph.num_factors(); ++f) {
        const Factor& fac = graph.factor(f);
        auto& out = r.factor_beliefs[static_cast<std::size_t>(f)];
        if (fac.arity() == 0) {
          out = Eigen::ArrayXd::Ones(1);
        } else if (fac.arity() == 1) {
          out = r.variable_beliefs[static_cast<std::size_t>(fac.scope()[0])];
        } else {
          const EdgeOfFactor ef = eof[static_cast<std::size_t>(f)];
          const auto& be = pr.factor_beliefs[static_cast<std::size_t>(ef.edge)];
          if (ef.same_orientation) {
            out = be;
          } else {
            const int ka = fac.cardinalities()[0];
            const int kb = fac.cardinalities()[1];
            out.resize(ka * kb);
            for (int b = 0; b < kb; ++b) {
              for (int a = 0; a < ka; ++a) out[a + ka * b] = be[b + kb * a];
            }
          }
        }
      }
      done = true;
    }
  }
  if (!done) r = detail::general_bp_marginals(graph, options_, maxp);
  r.seconds = seconds_since(t0);
  return r;
}

MapResult LoopyBp::solve_map(const FactorGraph& graph) const {
  const auto t0 = Clock::now();
  const bool maxp = options_.semiring.value_or(BpSemiring::kMaxProduct) == BpSemiring::kMaxProduct;
  MapResult r;
  bool done = false;
  if (options_.pairwise_fast_path && graph.is_pairwise()) {
    const PairwiseModel m = PairwiseModel::from(graph);
    if (detail::pairwise_bp_fits(m)) {
      detail::BpBuffers buffers;
      r = detail::pairwise_bp_map(m, options_, maxp, buffers);
      done = true;
    }
  }
  if (!done) r = detail::general_bp_map(graph, options_, maxp);
  r.energy = graph.energy(r.assignment);
  r.seconds = seconds_since(t0);
  return r;
}

}  // namespace pgm
