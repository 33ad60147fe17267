#include "pgm/loopy_bp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "detail/flattened_workspace.hpp"
#include "detail/lbp_general_engine.hpp"
#include "detail/lbp_pairwise_engine.hpp"
#include "detail/workspace.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

namespace {

constexpr EnumName<BpSchedule> kBpScheduleNames[] = {
    {BpSchedule::kParallel, "parallel"}, {BpSchedule::kSequential, "sequential"}, {BpSchedule::kResidual, "residual"}};

constexpr EnumName<BpSemiring> kBpSemiringNames[] = {{BpSemiring::kSumProduct, "sum"},
                                                     {BpSemiring::kMaxProduct, "max"}};

}  // namespace

std::string to_string(BpSchedule s) { return std::string(name_of(kBpScheduleNames, s)); }

BpSchedule parse_bp_schedule(std::string_view s) {
  return parse_name<OptionsError>(kBpScheduleNames, s, "schedule", kExpectedGotMessage);
}

std::string to_string(BpSemiring s) { return std::string(name_of(kBpSemiringNames, s, "max")); }

BpSemiring parse_bp_semiring(std::string_view s) {
  return parse_name<OptionsError>(kBpSemiringNames, s, "semiring", kExpectedGotMessage);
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
  validate_max_seconds(max_seconds);
}

LoopyBp::LoopyBp(Options options) : options_(std::move(options)) { options_.validate(); }

// The solver picks an engine: the pairwise one (detail/lbp_pairwise_engine.hpp)
// when the fast path is on and the model fits it, the general one
// (detail/lbp_general_engine.hpp) otherwise.
namespace {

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
  const Stopwatch watch;
  if (!options_.pairwise_fast_path || !detail::pairwise_bp_fits(model)) {
    // to_factor_graph() lays out the unary factors first, then the edges.
    MarginalResult r = solve_marginals(model.to_factor_graph());
    r.factor_beliefs.erase(r.factor_beliefs.begin(), r.factor_beliefs.begin() + model.num_variables());
    r.factor_beliefs.resize(static_cast<std::size_t>(model.num_edges()));
    r.seconds = watch.seconds();
    return r;
  }
  const bool maxp = options_.semiring.value_or(BpSemiring::kSumProduct) == BpSemiring::kMaxProduct;
  MarginalResult r = detail::pairwise_bp_marginals(model, options_, maxp, detail::buffers_of(workspace));
  r.seconds = watch.seconds();
  return r;
}

MapResult LoopyBp::solve_map(const PairwiseModel& model, Workspace& workspace) const {
  const Stopwatch watch;
  if (!options_.pairwise_fast_path || !detail::pairwise_bp_fits(model)) {
    MapResult r = solve_map(model.to_factor_graph());
    r.seconds = watch.seconds();
    return r;
  }
  const bool maxp = options_.semiring.value_or(BpSemiring::kMaxProduct) == BpSemiring::kMaxProduct;
  MapResult r = detail::pairwise_bp_map(model, options_, maxp, detail::buffers_of(workspace));
  r.energy = model.energy(r.assignment);
  r.seconds = watch.seconds();
  return r;
}

namespace {

// The edge beliefs of `r` (in the edges of m = PairwiseModel::from(graph))
// made the factor beliefs of `graph`, in its own factors and table order.
// Without parallel factors the k-th pairwise factor is edge k, in its
// orientation: the edge beliefs move to their factors' places in the same
// vector (capacity for every factor reserved by the engine), so that nothing
// is allocated besides the result.
void to_graph_factor_beliefs(const FactorGraph& graph, const PairwiseModel& m, MarginalResult& r) {
  const int nf = graph.num_factors();
  int pairwise = 0;
  for (const Factor& fac : graph.factors()) pairwise += fac.arity() == 2;
  std::vector<Eigen::ArrayXd>& out = r.factor_beliefs;
  const auto unary_or_constant = [&](const Factor& fac) {
    return fac.arity() == 0 ? Eigen::ArrayXd::Ones(1).eval()
                            : Eigen::ArrayXd(r.variable_beliefs[static_cast<std::size_t>(fac.scope()[0])]);
  };
  if (pairwise == m.num_edges()) {
    out.resize(static_cast<std::size_t>(nf));
    // From the back: edge k (k <= f) moves to factor f before its place is
    // written.
    int k = m.num_edges();
    for (int f = nf; f-- > 0;) {
      const Factor& fac = graph.factor(f);
      auto& slot = out[static_cast<std::size_t>(f)];
      if (fac.arity() == 2) {
        --k;
        if (k != f) slot = std::move(out[static_cast<std::size_t>(k)]);
      } else {
        slot = unary_or_constant(fac);
      }
    }
    return;
  }
  const std::vector<Eigen::ArrayXd> edge_beliefs = std::move(out);
  const auto eof = edges_of_factors(graph, m);
  out.assign(static_cast<std::size_t>(nf), Eigen::ArrayXd());
  for (int f = 0; f < nf; ++f) {
    const Factor& fac = graph.factor(f);
    auto& slot = out[static_cast<std::size_t>(f)];
    if (fac.arity() != 2) {
      slot = unary_or_constant(fac);
      continue;
    }
    const EdgeOfFactor ef = eof[static_cast<std::size_t>(f)];
    const auto& be = edge_beliefs[static_cast<std::size_t>(ef.edge)];
    if (ef.same_orientation) {
      slot = be;
    } else {
      const int ka = fac.cardinalities()[0];
      const int kb = fac.cardinalities()[1];
      slot.resize(ka * kb);
      for (int b = 0; b < kb; ++b) {
        for (int a = 0; a < ka; ++a) slot[a + ka * b] = be[b + kb * a];
      }
    }
  }
}

// solve_marginals(graph) with `m` to flatten a pairwise graph into and the
// engine's buffers; does not set seconds.
MarginalResult graph_marginals(const FactorGraph& graph, const LoopyBpOptions& o, PairwiseModel& m,
                               detail::BpBuffers& buffers) {
  const bool maxp = o.semiring.value_or(BpSemiring::kSumProduct) == BpSemiring::kMaxProduct;
  if (o.pairwise_fast_path && graph.is_pairwise()) {
    m.assign(graph);
    if (detail::pairwise_bp_fits(m)) {
      MarginalResult r =
          detail::pairwise_bp_marginals(m, o, maxp, buffers, static_cast<std::size_t>(graph.num_factors()));
      to_graph_factor_beliefs(graph, m, r);
      return r;
    }
  }
  return detail::general_bp_marginals(graph, o, maxp);
}

// solve_map(graph) as graph_marginals; sets neither energy nor seconds.
MapResult graph_map(const FactorGraph& graph, const LoopyBpOptions& o, PairwiseModel& m, detail::BpBuffers& buffers) {
  const bool maxp = o.semiring.value_or(BpSemiring::kMaxProduct) == BpSemiring::kMaxProduct;
  if (o.pairwise_fast_path && graph.is_pairwise()) {
    m.assign(graph);
    if (detail::pairwise_bp_fits(m)) return detail::pairwise_bp_map(m, o, maxp, buffers);
  }
  return detail::general_bp_map(graph, o, maxp);
}

}  // namespace

// A solve without a caller's slot is a solve with a fresh one.
MarginalResult LoopyBp::solve_marginals(const FactorGraph& graph) const {
  WorkspaceSlot slot;
  return solve_marginals_reusing(graph, slot);
}

MapResult LoopyBp::solve_map(const FactorGraph& graph) const {
  WorkspaceSlot slot;
  return solve_map_reusing(graph, slot);
}

MarginalResult LoopyBp::solve_marginals_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  const Stopwatch watch;
  auto& held = detail::flattened_workspace_in<Workspace>(slot);
  MarginalResult r = graph_marginals(graph, options_, held.model, detail::buffers_of(held.workspace));
  r.seconds = watch.seconds();
  return r;
}

MapResult LoopyBp::solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  const Stopwatch watch;
  auto& held = detail::flattened_workspace_in<Workspace>(slot);
  MapResult r = graph_map(graph, options_, held.model, detail::buffers_of(held.workspace));
  r.energy = graph.energy(r.assignment);
  r.seconds = watch.seconds();
  return r;
}

}  // namespace pgm
