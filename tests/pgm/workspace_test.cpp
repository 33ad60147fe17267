// Solves with a reused workspace (LoopyBp, TrwS, Icm, GreedyIcm, GraphCut,
// AlphaExpansion, AlphaBetaSwap, MeanField, Gibbs, JunctionTree, BruteForce)
// give exactly what solves without one give, over a run of models of
// different sizes, label counts and zero potentials, and with different
// options on one workspace.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pgm/alpha_beta_swap.hpp"
#include "pgm/alpha_expansion.hpp"
#include "pgm/brute_force.hpp"
#include "pgm/factor_graph.hpp"
#include "pgm/gibbs.hpp"
#include "pgm/graph_cut.hpp"
#include "pgm/greedy_icm.hpp"
#include "pgm/icm.hpp"
#include "pgm/inference_error.hpp"
#include "pgm/junction_tree.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/mean_field.hpp"
#include "pgm/pairwise_model.hpp"
#include "pgm/trw_s.hpp"
#include "test_models.hpp"

namespace pgm {
namespace {

// A random pairwise model: `n` variables of 1 to max_labels labels, random
// edges, a share of zero potentials.
PairwiseModel random_model(int n, int edges, int max_labels, double zero_share, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> card(1, max_labels);
  std::uniform_int_distribution<int> var(0, n - 1);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  std::vector<int> k(static_cast<std::size_t>(n));
  for (int& x : k) x = card(rng);
  PairwiseModel m;
  m.reset(k);
  for (int v = 0; v < n; ++v) {
    for (double& x : m.mutable_unary(v)) x = nd(rng);
  }
  for (int e = 0; e < edges; ++e) {
    const int i = var(rng);
    const int j = var(rng);
    if (i == j) continue;
    const auto t = m.add_edge(i, j);
    for (double& x : t) x = ud(rng) < zero_share ? -std::numeric_limits<double>::infinity() : nd(rng);
    t[0] = 0.0;  // every table keeps one non-zero entry
  }
  m.finalize();
  return m;
}

// Large, small, zeros, larger again, the first again.
std::vector<PairwiseModel> model_run() {
  std::vector<PairwiseModel> r;
  r.push_back(test::pairwise_grid(8, 9, 3, 1));
  r.push_back(random_model(5, 6, 4, 0.0, 2));
  r.push_back(random_model(30, 70, 4, 0.2, 3));
  r.push_back(test::pairwise_grid(12, 12, 2, 4));
  r.push_back(test::pairwise_grid(8, 9, 3, 1));
  return r;
}

// Equal, or both NaN (Gibbs reports no change).
bool same_value(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

void expect_same(const MapResult& a, const MapResult& b) {
  EXPECT_EQ(a.assignment, b.assignment);
  EXPECT_EQ(a.energy, b.energy);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_PRED2(same_value, a.last_change, b.last_change);
  EXPECT_EQ(a.lower_bound, b.lower_bound);
}

void expect_same(const GraphCutResult& a, const GraphCutResult& b) {
  expect_same(static_cast<const MapResult&>(a), static_cast<const MapResult&>(b));
  EXPECT_EQ(a.truncated_terms, b.truncated_terms);
  EXPECT_EQ(a.max_truncation, b.max_truncation);
  EXPECT_EQ(a.cuts, b.cuts);
}

void expect_same(const MarginalResult& a, const MarginalResult& b) {
  ASSERT_EQ(a.variable_beliefs.size(), b.variable_beliefs.size());
  for (std::size_t v = 0; v < a.variable_beliefs.size(); ++v) {
    EXPECT_TRUE((a.variable_beliefs[v] == b.variable_beliefs[v]).all()) << "variable " << v;
  }
  ASSERT_EQ(a.factor_beliefs.size(), b.factor_beliefs.size());
  for (std::size_t f = 0; f < a.factor_beliefs.size(); ++f) {
    EXPECT_TRUE((a.factor_beliefs[f] == b.factor_beliefs[f]).all()) << "edge " << f;
  }
  EXPECT_EQ(a.log_z, b.log_z);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_PRED2(same_value, a.last_change, b.last_change);
}

std::vector<LoopyBp::Options> bp_options() {
  std::vector<LoopyBp::Options> r;
  for (BpSchedule s : {BpSchedule::kParallel, BpSchedule::kSequential, BpSchedule::kResidual}) {
    LoopyBp::Options o;
    o.schedule = s;
    o.max_iterations = 40;
    r.push_back(o);
    o.damping = 0.3;
    o.semiring = BpSemiring::kMaxProduct;
    r.push_back(o);
  }
  return r;
}

TEST(LoopyBpWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  const auto models = model_run();
  LoopyBp::Workspace ws;
  for (const LoopyBp::Options& o : bp_options()) {
    const LoopyBp bp(o);
    for (std::size_t k = 0; k < models.size(); ++k) {
      SCOPED_TRACE("schedule " + to_string(o.schedule) + ", model " + std::to_string(k));
      expect_same(bp.solve_marginals(models[k], ws), bp.solve_marginals(models[k]));
      expect_same(bp.solve_map(models[k], ws), bp.solve_map(models[k]));
    }
  }
  // A workspace moves.
  LoopyBp::Workspace moved = std::move(ws);
  const LoopyBp bp;
  expect_same(bp.solve_map(models[0], moved), bp.solve_map(models[0]));
}

TEST(TrwSWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  const auto models = model_run();
  TrwS::Workspace ws;
  for (int iterations : {3, 50}) {
    TrwS::Options o;
    o.max_iterations = iterations;
    const TrwS trws(o);
    for (std::size_t k = 0; k < models.size(); ++k) {
      SCOPED_TRACE("model " + std::to_string(k));
      expect_same(trws.solve(models[k], ws), trws.solve(models[k]));
    }
  }
}

TEST(IcmWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  const auto models = model_run();
  Icm::Workspace ws;
  std::vector<Icm::Options> options(3);
  options[1].order = IcmOrder::kRandom;
  options[1].restarts = 3;
  options[1].seed = 5;
  options[2].start = IcmStart::kRandom;
  options[2].max_sweeps = 2;
  for (const Icm::Options& o : options) {
    const Icm icm(o);
    for (std::size_t k = 0; k < models.size(); ++k) {
      SCOPED_TRACE("model " + std::to_string(k));
      expect_same(icm.solve(models[k], ws), icm.solve(models[k]));
    }
  }
  // More variables than the stack buffers hold.
  const PairwiseModel big = test::pairwise_grid(20, 20, 70, 9);
  expect_same(Icm().solve(big, ws), Icm().solve(big));
}

// Binary models for the graph cut: large, small, zeros, larger, the first again.
std::vector<PairwiseModel> binary_model_run() {
  std::vector<PairwiseModel> r;
  r.push_back(test::pairwise_grid(8, 9, 2, 11));
  r.push_back(random_model(5, 6, 2, 0.0, 12));
  r.push_back(random_model(30, 70, 2, 0.2, 13));
  r.push_back(test::pairwise_grid(12, 12, 2, 14));
  r.push_back(test::pairwise_grid(8, 9, 2, 11));
  return r;
}

// A binary grid whose pairwise terms are all attractive (submodular).
PairwiseModel attractive_grid(int rows, int cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  PairwiseModel m;
  m.reset(std::vector<int>(static_cast<std::size_t>(rows * cols), 2));
  for (int v = 0; v < rows * cols; ++v) {
    for (double& x : m.mutable_unary(v)) x = nd(rng);
  }
  for (int v = 0; v + 1 < rows * cols; ++v) {
    for (int u : {v + 1, v + cols}) {
      if (u >= rows * cols || (u == v + 1 && (v + 1) % cols == 0)) continue;
      const auto t = m.add_edge(v, u);
      const double w = std::abs(nd(rng));
      t[0] = w;
      t[3] = w;
    }
  }
  m.finalize();
  return m;
}

TEST(GreedyIcmWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  const auto models = model_run();
  GreedyIcm::Workspace ws;
  std::vector<GreedyIcm::Options> options(2);
  options[1].start = IcmStart::kRandom;
  options[1].seed = 7;
  options[1].max_steps = 5;
  for (const GreedyIcm::Options& o : options) {
    const GreedyIcm greedy(o);
    for (std::size_t k = 0; k < models.size(); ++k) {
      SCOPED_TRACE("model " + std::to_string(k));
      expect_same(greedy.solve(models[k], ws), greedy.solve(models[k]));
    }
  }
}

TEST(GraphCutWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  GraphCut::Workspace ws;
  GraphCut::Options truncate;
  truncate.non_submodular = NonSubmodular::kTruncate;
  const GraphCut cut(truncate);
  const auto models = binary_model_run();
  for (std::size_t k = 0; k < models.size(); ++k) {
    SCOPED_TRACE("model " + std::to_string(k));
    expect_same(cut.run(models[k], ws), cut.run(models[k]));
    expect_same(cut.solve(models[k], ws), cut.solve(models[k]));
  }
  // Exact cuts (a lower bound) after truncated ones, and a refused model
  // leaves the workspace usable.
  const GraphCut exact;
  const PairwiseModel attractive = attractive_grid(9, 7, 15);
  expect_same(exact.run(attractive, ws), exact.run(attractive));
  EXPECT_THROW(exact.run(models[2], ws), ModelError);
  expect_same(exact.run(attractive, ws), exact.run(attractive));
}

template <class Solver>
void expect_move_maker_reuse() {
  const auto models = model_run();
  typename Solver::Workspace ws;
  for (int sweeps : {1, 100}) {
    MoveMakingOptions o;
    o.max_sweeps = sweeps;
    const Solver solver(o);
    for (std::size_t k = 0; k < models.size(); ++k) {
      SCOPED_TRACE("model " + std::to_string(k) + ", sweeps " + std::to_string(sweeps));
      expect_same(solver.run(models[k], ws), solver.run(models[k]));
      expect_same(solver.solve(models[k], ws), solver.solve(models[k]));
    }
  }
}

TEST(AlphaExpansionWorkspace, GivesTheResultsOfSolvesWithoutOne) { expect_move_maker_reuse<AlphaExpansion>(); }

TEST(AlphaBetaSwapWorkspace, GivesTheResultsOfSolvesWithoutOne) { expect_move_maker_reuse<AlphaBetaSwap>(); }

TEST(MoveMakingWorkspace, ServesBothMoveMakers) {
  const auto models = model_run();
  MoveMakingSolver::Workspace ws;
  const AlphaExpansion expansion;
  const AlphaBetaSwap swap;
  for (const PairwiseModel& m : models) {
    expect_same(expansion.run(m, ws), expansion.run(m));
    expect_same(swap.run(m, ws), swap.run(m));
  }
}

// The factor graphs of the model run, and one with a factor of three
// variables and zeros (mean field's general path and restart).
std::vector<FactorGraph> graph_run() {
  std::vector<FactorGraph> r;
  for (const PairwiseModel& m : model_run()) r.push_back(m.to_factor_graph());
  FactorGraph g;
  g.add_variables(4, 3);
  std::mt19937_64 rng(21);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int v = 0; v < 4; ++v) {
    Eigen::ArrayXd u(3);
    for (double& x : u) x = nd(rng);
    g.add_unary(v, u);
  }
  Eigen::ArrayXd t(27);
  for (int k = 0; k < 27; ++k) t[k] = k % 4 == 0 ? -std::numeric_limits<double>::infinity() : nd(rng);
  g.add_factor({0, 1, 2}, t);
  Eigen::MatrixXd p(3, 3);
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) p(a, b) = a == b ? 0.0 : -std::numeric_limits<double>::infinity();
  }
  g.add_pairwise(2, 3, p);
  r.insert(r.begin() + 2, g);
  return r;
}

TEST(MeanFieldWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  const auto graphs = graph_run();
  MeanField::Workspace ws;
  std::vector<MeanField::Options> options(2);
  options[0].max_iterations = 50;
  options[1].init = MeanField::Init::kUniform;
  options[1].damping = 0.4;
  options[1].max_iterations = 7;
  for (const MeanField::Options& o : options) {
    const MeanField mf(o);
    for (std::size_t k = 0; k < graphs.size(); ++k) {
      SCOPED_TRACE("graph " + std::to_string(k));
      expect_same(mf.solve_marginals(graphs[k], ws), mf.solve_marginals(graphs[k]));
      expect_same(mf.solve_map(graphs[k], ws), mf.solve_map(graphs[k]));
    }
  }
}

TEST(GibbsWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  const auto graphs = graph_run();
  Gibbs::Workspace ws;
  std::vector<Gibbs::Options> options(2);
  options[0].burn_in = 5;
  options[0].num_samples = 20;
  options[1].seed = 3;
  options[1].burn_in = 0;
  options[1].num_samples = 9;
  options[1].thinning = 2;
  options[1].rao_blackwell = false;
  for (const Gibbs::Options& o : options) {
    const Gibbs gibbs(o);
    for (std::size_t k = 0; k < graphs.size(); ++k) {
      SCOPED_TRACE("graph " + std::to_string(k));
      expect_same(gibbs.solve_marginals(graphs[k], ws), gibbs.solve_marginals(graphs[k]));
      expect_same(gibbs.solve_map(graphs[k], ws), gibbs.solve_map(graphs[k]));
    }
  }
}

// Graphs for the exact methods: the graph run (a structure again right
// after itself, with other tables; a larger one; a higher-order factor with
// zeros; the first again), then a forest with a constant factor, an
// impossible model and a graph whose tables need more storage than any
// before.
std::vector<FactorGraph> exact_graph_run() {
  std::vector<FactorGraph> r = graph_run();
  r.insert(r.begin() + 1, test::pairwise_grid(8, 9, 3, 2).to_factor_graph());
  FactorGraph forest;
  forest.add_variables(5, 2);
  Eigen::MatrixXd p(2, 2);
  p << 0.5, -1.0, 0.25, 2.0;
  forest.add_pairwise(0, 1, p);
  forest.add_pairwise(3, 4, p);
  forest.add_factor({}, Eigen::ArrayXd::Constant(1, 0.75));
  r.push_back(forest);
  FactorGraph impossible;
  impossible.add_variables(3, 2);
  const double z = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd same(2, 2);
  same << 0.0, z, z, 0.0;
  Eigen::MatrixXd differ(2, 2);
  differ << z, 0.0, 0.0, z;
  impossible.add_pairwise(0, 1, same);
  impossible.add_pairwise(1, 2, same);
  impossible.add_pairwise(0, 2, differ);
  r.push_back(impossible);
  r.push_back(test::pairwise_grid(6, 30, 3, 5).to_factor_graph());
  r.push_back(r.front());
  return r;
}

TEST(JunctionTreeWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  const auto graphs = exact_graph_run();
  JunctionTree::Workspace ws;
  std::vector<JunctionTree::Options> options(4);
  options[1].factor_beliefs = false;
  options[2].heuristic = EliminationHeuristic::kMinWeight;
  options[3].heuristic = EliminationHeuristic::kMinDegree;
  for (const JunctionTree::Options& o : options) {
    const JunctionTree jt(o);
    for (std::size_t k = 0; k < graphs.size(); ++k) {
      SCOPED_TRACE("graph " + std::to_string(k) + ", heuristic " + to_string(o.heuristic));
      expect_same(jt.solve_marginals(graphs[k], ws), jt.solve_marginals(graphs[k]));
      expect_same(jt.solve_map(graphs[k], ws), jt.solve_map(graphs[k]));
      expect_same(jt.solve_marginals(graphs[k], ws), jt.solve_marginals(graphs[k]));
    }
  }
  // Options that change the structure of one graph: a given order, and a
  // limit that refuses it (the workspace stays usable).
  const FactorGraph& g = graphs.front();
  JunctionTree::Options given;
  given.heuristic = EliminationHeuristic::kGiven;
  for (VarIndex v = g.num_variables(); v-- > 0;) given.elimination_order.push_back(v);
  const JunctionTree reversed(given);
  expect_same(reversed.solve_marginals(g, ws), reversed.solve_marginals(g));
  JunctionTree::Options narrow;
  narrow.max_clique_states = 4;
  EXPECT_THROW(JunctionTree(narrow).solve_marginals(g, ws), InferenceError);
  expect_same(JunctionTree().solve_map(g, ws), JunctionTree().solve_map(g));
  expect_same(reversed.solve_map(g, ws), reversed.solve_map(g));
  // A workspace moves.
  JunctionTree::Workspace moved = std::move(ws);
  expect_same(JunctionTree().solve_marginals(g, moved), JunctionTree().solve_marginals(g));
}

TEST(BruteForceWorkspace, GivesTheResultsOfSolvesWithoutOne) {
  std::vector<FactorGraph> graphs;
  for (const FactorGraph& g : exact_graph_run()) {
    if (g.num_variables() <= 12) graphs.push_back(g);
  }
  graphs.push_back(test::pairwise_grid(3, 4, 3, 6).to_factor_graph());
  graphs.push_back(graphs.front());
  ASSERT_GE(graphs.size(), 5u);
  BruteForce::Workspace ws;
  std::vector<BruteForce::Options> options(2);
  options[1].factor_beliefs = false;
  for (const BruteForce::Options& o : options) {
    const BruteForce bf(o);
    for (std::size_t k = 0; k < graphs.size(); ++k) {
      SCOPED_TRACE("graph " + std::to_string(k));
      expect_same(bf.solve_marginals(graphs[k], ws), bf.solve_marginals(graphs[k]));
      expect_same(bf.solve_map(graphs[k], ws), bf.solve_map(graphs[k]));
    }
  }
}

// Through the interfaces: a slot holds the workspace of whichever solver
// used it last, and the results are those of solve().
TEST(WorkspaceSlot, GivesTheResultsOfSolvesWithoutOne) {
  const auto graphs = exact_graph_run();
  const JunctionTree jt;
  const BruteForce bf;
  const Icm icm;  // its workspace and flattened model take the slot in turn
  WorkspaceSlot slot;
  for (std::size_t k = 0; k < graphs.size(); ++k) {
    SCOPED_TRACE("graph " + std::to_string(k));
    const FactorGraph& g = graphs[k];
    const MapSolver& map = jt;
    const MarginalSolver& marginals = jt;
    expect_same(map.solve_map_reusing(g, slot), map.solve(g));
    expect_same(marginals.solve_marginals_reusing(g, slot), marginals.solve(g));
    if (g.num_variables() <= 12) {
      expect_same(bf.as_map_solver().solve_map_reusing(g, slot), bf.solve_map(g));
      expect_same(bf.as_marginal_solver().solve_marginals_reusing(g, slot), bf.solve_marginals(g));
    }
    expect_same(static_cast<const MapSolver&>(icm).solve_map_reusing(g, slot), icm.solve(g));
  }
}

// Factor graphs that flatten to something else than their own factors: two
// unary factors on one variable, a pairwise factor repeated in the other
// orientation, a constant factor. `labels` labels per variable.
FactorGraph graph_with_parallel_factors(int labels, std::uint64_t seed) {
  FactorGraph g = test::pairwise_grid(4, 5, labels, seed).to_factor_graph();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::ArrayXd u(labels);
  for (double& x : u) x = nd(rng);
  g.add_unary(3, u);
  Eigen::ArrayXd t(labels * labels);
  for (double& x : t) x = nd(rng);
  g.add_factor({1, 0}, t);   // parallel to the grid's edge (0, 1), reversed
  g.add_factor({6, 11}, t);  // a new edge
  g.add_factor({}, Eigen::ArrayXd::Constant(1, -0.5));
  return g;
}

// Pairwise graphs of several sizes in sequence (the model run, then graphs
// with parallel factors, then the first again); labels up to `max_labels`.
std::vector<FactorGraph> pairwise_graph_run(int max_labels) {
  std::vector<FactorGraph> r;
  if (max_labels > 2) {
    for (const PairwiseModel& m : model_run()) r.push_back(m.to_factor_graph());
    r.push_back(graph_with_parallel_factors(3, 41));
  } else {
    r.push_back(test::pairwise_grid(8, 9, 2, 1).to_factor_graph());
    r.push_back(random_model(5, 6, 2, 0.0, 2).to_factor_graph());
    r.push_back(random_model(30, 70, 2, 0.0, 3).to_factor_graph());
    r.push_back(test::pairwise_grid(12, 12, 2, 4).to_factor_graph());
  }
  r.push_back(graph_with_parallel_factors(2, 42));
  r.push_back(r.front());
  return r;
}

void expect_same_map(const MapSolver& solver, const std::vector<FactorGraph>& graphs) {
  SCOPED_TRACE(solver.name());
  WorkspaceSlot slot;
  for (int round = 0; round < 2; ++round) {
    for (std::size_t k = 0; k < graphs.size(); ++k) {
      SCOPED_TRACE("graph " + std::to_string(k));
      const MapResult reused = solver.solve_map_reusing(graphs[k], slot);
      const MapResult plain = solver.solve(graphs[k]);
      expect_same(reused, plain);
      EXPECT_EQ(reused.truncated_terms, plain.truncated_terms);
    }
  }
  EXPECT_NE(slot, nullptr);  // the solver keeps its buffers there
}

void expect_same_marginals(const MarginalSolver& solver, const std::vector<FactorGraph>& graphs) {
  SCOPED_TRACE(solver.name());
  WorkspaceSlot slot;
  for (int round = 0; round < 2; ++round) {
    for (std::size_t k = 0; k < graphs.size(); ++k) {
      SCOPED_TRACE("graph " + std::to_string(k));
      expect_same(solver.solve_marginals_reusing(graphs[k], slot), solver.solve(graphs[k]));
    }
  }
  EXPECT_NE(slot, nullptr);
}

// Through the slot, every method with a pairwise path: the flattened model
// and the solver's workspace are kept from graph to graph, and the results
// are those of solve(graph), over graphs of different sizes in sequence.
TEST(WorkspaceSlot, OfEveryPairwiseMethodGivesTheResultsOfSolvesWithoutOne) {
  const auto graphs = pairwise_graph_run(4);
  // The methods that take any factor graph also get one of higher order.
  std::vector<FactorGraph> any = graph_run();
  any.insert(any.end(), graphs.begin(), graphs.end());

  Icm::Options random_icm;
  random_icm.order = IcmOrder::kRandom;
  random_icm.restarts = 2;
  expect_same_map(Icm(), any);
  expect_same_map(Icm(random_icm), any);
  expect_same_map(GreedyIcm(), any);

  std::vector<LoopyBp::Options> bp = bp_options();
  bp.push_back(bp.front());
  bp.back().pairwise_fast_path = false;
  for (const LoopyBp::Options& o : bp) {
    SCOPED_TRACE("schedule " + to_string(o.schedule) + ", damping " + std::to_string(o.damping));
    const LoopyBp lbp(o);
    expect_same_map(lbp, any);
    expect_same_marginals(lbp, any);
    // MAP and marginals in turn on one slot.
    WorkspaceSlot slot;
    for (const FactorGraph& g : graphs) {
      expect_same(lbp.as_map_solver().solve_map_reusing(g, slot), lbp.solve_map(g));
      expect_same(lbp.as_marginal_solver().solve_marginals_reusing(g, slot), lbp.solve_marginals(g));
    }
  }

  TrwS::Options trws;
  trws.max_iterations = 30;
  expect_same_map(TrwS(trws), graphs);
  expect_same_map(AlphaExpansion(), graphs);
  expect_same_map(AlphaBetaSwap(), graphs);
  GraphCut::Options cut;
  cut.non_submodular = NonSubmodular::kTruncate;
  expect_same_map(GraphCut(cut), pairwise_graph_run(2));

  MeanField::Options mf;
  mf.max_iterations = 20;
  expect_same_map(MeanField(mf).as_map_solver(), any);
  expect_same_marginals(MeanField(mf).as_marginal_solver(), any);
  Gibbs::Options gibbs;
  gibbs.burn_in = 5;
  gibbs.num_samples = 10;
  expect_same_map(Gibbs(gibbs).as_map_solver(), any);
  expect_same_marginals(Gibbs(gibbs).as_marginal_solver(), any);
}

// A graph that a pairwise-only method refuses is refused through the slot
// with the same message, and the slot then serves the next graph.
TEST(WorkspaceSlot, RefusesWhatSolveRefusesAndStaysUsable) {
  const std::vector<FactorGraph> higher = graph_run();
  const FactorGraph& ternary = higher[2];
  ASSERT_FALSE(ternary.is_pairwise());
  const FactorGraph good = test::pairwise_grid(5, 6, 2, 9).to_factor_graph();
  FactorGraph bad_value = good;
  // Two unary factors whose sum overflows to +infinity, which the flattened
  // model refuses.
  bad_value.add_unary(4, Eigen::ArrayXd::Constant(2, 1e308));
  bad_value.add_unary(4, Eigen::ArrayXd::Constant(2, 1e308));
  const TrwS trws;
  const AlphaExpansion expansion;
  GraphCut::Options truncate;
  truncate.non_submodular = NonSubmodular::kTruncate;
  const GraphCut cut(truncate);
  const Icm icm;
  for (const MapSolver* solver : std::vector<const MapSolver*>{&trws, &expansion, &cut, &icm}) {
    SCOPED_TRACE(solver->name());
    WorkspaceSlot slot;
    expect_same(solver->solve_map_reusing(good, slot), solver->solve(good));
    for (const FactorGraph* g : std::vector<const FactorGraph*>{&ternary, &bad_value}) {
      if (solver == &icm && g == &ternary) continue;  // icm takes it
      std::string plain, reused;
      try {
        (void)solver->solve(*g);
      } catch (const ModelError& e) {
        plain = e.what();
      }
      try {
        (void)solver->solve_map_reusing(*g, slot);
      } catch (const ModelError& e) {
        reused = e.what();
      }
      EXPECT_FALSE(plain.empty());
      EXPECT_EQ(reused, plain);
      expect_same(solver->solve_map_reusing(good, slot), solver->solve(good));
    }
  }
}

// PairwiseModel::assign refills a model in place with what from() gives.
TEST(PairwiseModelAssign, GivesWhatFromGives) {
  std::vector<FactorGraph> graphs = pairwise_graph_run(4);
  PairwiseModel m;
  for (std::size_t k = 0; k < graphs.size(); ++k) {
    SCOPED_TRACE("graph " + std::to_string(k));
    m.assign(graphs[k]);
    const PairwiseModel fresh = PairwiseModel::from(graphs[k]);
    EXPECT_EQ(m.cardinalities(), fresh.cardinalities());
    EXPECT_EQ(m.constant(), fresh.constant());
    ASSERT_EQ(m.num_edges(), fresh.num_edges());
    EXPECT_EQ(m.pairwise(), fresh.pairwise());
    for (int v = 0; v < m.num_variables(); ++v) {
      const auto a = m.unary(v);
      const auto b = fresh.unary(v);
      EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << "variable " << v;
      const auto ia = m.incident(v);
      const auto ib = fresh.incident(v);
      ASSERT_EQ(ia.size(), ib.size());
      for (std::size_t q = 0; q < ia.size(); ++q) {
        EXPECT_EQ(ia[q].edge, ib[q].edge);
        EXPECT_EQ(ia[q].other, ib[q].other);
        EXPECT_EQ(ia[q].table, ib[q].table);
      }
    }
    for (int e = 0; e < m.num_edges(); ++e) {
      EXPECT_EQ(m.edges()[static_cast<std::size_t>(e)].i, fresh.edges()[static_cast<std::size_t>(e)].i);
      EXPECT_EQ(m.edges()[static_cast<std::size_t>(e)].j, fresh.edges()[static_cast<std::size_t>(e)].j);
      EXPECT_EQ(m.edges()[static_cast<std::size_t>(e)].offset, fresh.edges()[static_cast<std::size_t>(e)].offset);
    }
  }
}

TEST(SolverWorkspace, IsUsableAfterBeingMovedFrom) {
  const PairwiseModel m = test::pairwise_grid(6, 5, 3, 31);
  Icm::Workspace ws;
  Icm::Workspace other = std::move(ws);
  const Icm icm;
  expect_same(icm.solve(m, ws), icm.solve(m));  // NOLINT(bugprone-use-after-move): documented as usable
  expect_same(icm.solve(m, other), icm.solve(m));
  ws = std::move(other);
  expect_same(icm.solve(m, ws), icm.solve(m));
}

}  // namespace
}  // namespace pgm
