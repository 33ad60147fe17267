#pragma once
// Exact inference on a junction tree (clique tree).
//
// 1. An elimination order of the variables is chosen by a greedy heuristic
//    (min-fill by default) on the interaction graph (variables joined when
//    they share a factor), or given by the caller.
// 2. Eliminating the variables in that order yields the elimination cliques;
//    cliques contained in another are merged away and the rest are joined
//    along the elimination tree, which is a maximum-weight spanning tree of
//    the clique graph with separator sizes as weights, so the tree has the
//    running-intersection property. Disconnected models give a forest.
// 3. Every factor is multiplied into one clique that contains its scope; two
//    passes of messages (collect to each root, distribute back; Hugin form,
//    in log space) calibrate the tree. Sum-product gives exact variable and
//    factor beliefs and log Z; max-product and a traceback from each root give
//    an exact MAP assignment.
//
// Time and memory are linear in the total number of clique states, which
// grows exponentially with the width of the elimination order. The limit is
// set by memory: by default the clique tables (8 bytes per state) and the
// separator messages may take half of the physical memory
// (kDefaultMemoryFraction); Options::max_memory_bytes sets another limit and
// Options::max_clique_states an optional limit on the states of one clique.
// Both are checked after the elimination and before any table is allocated;
// a refusal names the width, the largest clique and the memory needed.
//
// Passes (sum-product): collect sends each clique's log-sum-exp onto its
// separator in one pass (a running maximum per separator entry, one
// exponential per entry); distribute turns each calibrated clique table into
// probabilities in place (one exponential per entry), takes the beliefs of
// the variables and factors it holds (a root also its tree's share of log Z,
// the sum of those probabilities), and sends each child the sum onto their
// separator. Each variable's belief comes from the smallest clique that
// contains it. All clique tables of a solve are one block of memory, and all
// separator messages another.
//
// Repeated solves: JunctionTree::Workspace keeps the buffers of a solve (see
// its comment for what a solve given it still allocates).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pgm/map_marginal_solver.hpp"
#include "pgm/workspace.hpp"

namespace pgm {

// Min-fill and min-degree are each run twice, ties broken by fewest clique
// states (then lowest index) and by lowest index alone; the order with fewer
// clique states in all is kept.
enum class EliminationHeuristic {
  kMinFill,    // fewest fill edges added
  kMinDegree,  // fewest remaining neighbours
  kMinWeight,  // fewest states in the clique formed (ties: lowest index)
  kGiven,      // JunctionTreeOptions::elimination_order
};
/// "min_fill" | "min_degree" | "min_weight" | "given".
std::string to_string(EliminationHeuristic h);
/// Parses the names of to_string; throws OptionsError listing them otherwise.
EliminationHeuristic parse_elimination_heuristic(std::string_view text);

struct JunctionTreeOptions {
  /// How the elimination order is chosen.
  EliminationHeuristic heuristic = EliminationHeuristic::kMinFill;
  /// With kGiven: every variable exactly once, first eliminated first.
  std::vector<VarIndex> elimination_order;
  /// Largest number of states (product of cardinalities) a clique may have;
  /// 0 (the default): no limit of its own, only max_memory_bytes. A model
  /// needing more throws InferenceError before allocating tables.
  std::uint64_t max_clique_states = 0;
  /// Largest memory in bytes the tables of one solve may take (see
  /// JunctionTreeStructure::table_bytes); 0 (the default):
  /// kDefaultMemoryFraction of the physical memory. A model needing more
  /// throws InferenceError before allocating tables.
  std::uint64_t max_memory_bytes = 0;
  /// Whether solve_marginals also fills MarginalResult::factor_beliefs.
  bool factor_beliefs = true;

  /// Throws OptionsError naming the bad field.
  void validate() const;
  /// The memory limit in force: max_memory_bytes, or the default share of
  /// the physical memory when it is 0.
  std::uint64_t memory_limit() const;
};

/// Share of the physical memory the junction tree's tables may take by default.
inline constexpr double kDefaultMemoryFraction = 0.5;
/// Bytes of physical memory of this machine (sysconf), 0 when unknown.
std::uint64_t physical_memory_bytes();

/// The tree built for a graph: cliques, their parents and separators.
struct JunctionTreeStructure {
  /// The order in which variables were eliminated.
  std::vector<VarIndex> elimination_order;
  /// Variables of each clique, in increasing index order.
  std::vector<std::vector<VarIndex>> cliques;
  /// Parent clique of each clique, -1 for the root of each tree of the forest.
  std::vector<int> parent;
  /// Variables shared with the parent (empty for roots), increasing order.
  std::vector<std::vector<VarIndex>> separators;
  /// The clique each factor is multiplied into (-1 for constant factors).
  std::vector<int> factor_clique;
  /// The smallest clique containing each variable (its belief comes from it).
  std::vector<int> variable_clique;
  /// States of the largest clique, of all cliques together and of all
  /// separators together (saturating at 2^63).
  std::uint64_t largest_clique_states = 0;
  std::uint64_t total_clique_states = 0;
  std::uint64_t total_separator_states = 0;

  /// Number of variables of the largest clique minus one (-1 when empty).
  int width() const;
  /// Memory the tables of a solve take: 8 bytes per clique and separator
  /// state (saturating).
  std::uint64_t table_bytes() const;
};

namespace detail {
struct JunctionTreeBuffers;
}  // namespace detail

/// A JunctionTree object is not changed by solving: one object may solve on
/// several threads at once. The buffers of a solve are its own, or those of
/// the Workspace it is given.
class JunctionTree : public MapMarginalSolver {
 public:
  using Options = JunctionTreeOptions;

  /// The buffers of a solve, kept from one solve to the next (MAP and
  /// marginals, any options, one workspace per thread):
  /// - the structure (elimination order, cliques, tree) and the tables'
  ///   layout, with the graph's cardinalities and factor scopes they were
  ///   built from. A graph with the same cardinalities and scopes, in the
  ///   same order (other tables), solved with the same elimination options,
  ///   keeps them; any other graph gets them built anew (elimination and
  ///   layout allocate then, as a solve without a workspace does).
  /// - one block for all clique tables and one for all separator messages,
  ///   which grow to the largest model solved and never shrink (release them
  ///   by destroying or moving from the workspace);
  /// - the scratch of the passes.
  /// A solve of a graph with the structure of the one solved before, with
  /// the same elimination options, allocates only its result (the
  /// assignment; the beliefs and their vectors), except that the first
  /// solve of a structure with factor_beliefs allocates the factors' choice
  /// of clique once. A solve of another structure allocates its structure and
  /// layout, and table storage only when its tables or messages need more
  /// entries than the largest solved before. Results are exactly those of
  /// a solve without a workspace.
  using Workspace = SolverWorkspace<detail::JunctionTreeBuffers>;

  explicit JunctionTree(Options options = {});

  std::string name() const override { return "junction_tree"; }

  /// The elimination order, cliques and tree for `graph`, without any table.
  /// Throws InferenceError when a clique exceeds max_clique_states or the
  /// tables would exceed the memory limit, and OptionsError when a given
  /// order is not a permutation of the variables.
  JunctionTreeStructure structure(const FactorGraph& graph) const;

  /// An exact MAP assignment (ties broken arbitrarily but consistently);
  /// energy = lower_bound = its energy, +infinity when every assignment
  /// violates a hard constraint. iterations = 1, converged = true, stop reason
  /// exact.
  using MapMarginalSolver::solve_map;  // the PairwiseModel overload, through to_factor_graph()
  MapResult solve_map(const FactorGraph& graph) const override;
  /// The same with the buffers of `workspace` (see Workspace); equal results.
  MapResult solve_map(const FactorGraph& graph, Workspace& workspace) const;
  /// solve_map(graph, workspace) with a Workspace held in `slot`.
  MapResult solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;

  /// Exact variable and factor beliefs and log Z. When Z = 0 log_z is
  /// -infinity and the beliefs of an impossible component are uniform.
  /// iterations = 1, converged = true, stop reason exact.
  MarginalResult solve_marginals(const FactorGraph& graph) const override;
  /// The same with the buffers of `workspace` (see Workspace); equal results.
  MarginalResult solve_marginals(const FactorGraph& graph, Workspace& workspace) const;
  /// solve_marginals(graph, workspace) with a Workspace held in `slot`.
  MarginalResult solve_marginals_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const override;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace pgm
