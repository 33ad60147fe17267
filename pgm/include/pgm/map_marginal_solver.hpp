#pragma once
// Base for algorithms that offer both interfaces of inference.hpp (belief
// propagation, exact methods). MapSolver::solve and MarginalSolver::solve share
// a signature but not a return type, so one class cannot override both
// directly; MapMarginalSolver forwards them to solve_map and solve_marginals.
// Call those two on the concrete class; use the interfaces through pointers or
// references to MapSolver / MarginalSolver.

#include <string>

#include "pgm/inference.hpp"

namespace pgm {

namespace detail {

class MapSide : public MapSolver {
 public:
  MapResult solve(const FactorGraph& graph) const final { return solve_map(graph); }
  MapResult solve(const PairwiseModel& model) const final { return solve_map(model); }
  virtual MapResult solve_map(const FactorGraph& graph) const = 0;
  /// Converts by default (see MapSolver::solve).
  virtual MapResult solve_map(const PairwiseModel& model) const { return solve_map(model.to_factor_graph()); }
};

class MarginalSide : public MarginalSolver {
 public:
  MarginalResult solve(const FactorGraph& graph) const final { return solve_marginals(graph); }
  virtual MarginalResult solve_marginals(const FactorGraph& graph) const = 0;
};

}  // namespace detail

/// Implement name(), solve_map() and solve_marginals().
class MapMarginalSolver : public detail::MapSide, public detail::MarginalSide {
 public:
  std::string name() const override = 0;
  /// This object as a MapSolver / MarginalSolver (saves a cast at call sites).
  const MapSolver& as_map_solver() const { return *this; }
  const MarginalSolver& as_marginal_solver() const { return *this; }
};

}  // namespace pgm
