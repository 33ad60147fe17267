#pragma once
// The two small interfaces every inference algorithm of the library sits
// behind: MAP (an assignment and its energy) and marginals (variable and
// factor beliefs, log Z). Each algorithm lives in its own header/source pair,
// takes an Options struct with in-class defaults and a validate() that names
// the bad field, and returns one of the result structs below.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pgm/factor_graph.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm {

/// What an algorithm reports after each iteration (a sweep, a round of
/// messages, a sample). Returning false from the callback stops the run; the
/// result then says converged = false.
struct IterationInfo {
  int iteration = 0;    // 1-based
  double change = 0.0;  // algorithm-specific: max message change, energy decrease, ...
  double energy = 0.0;  // current energy where the algorithm has one, else NaN
};
using IterationCallback = std::function<bool(const IterationInfo&)>;

/// Fields every result carries.
struct RunStats {
  int iterations = 0;
  bool converged = false;
  double last_change = 0.0;  // change of the last iteration (see IterationInfo)
  double seconds = 0.0;      // wall time of solve()
};

struct MapResult : RunStats {
  Assignment assignment;
  double energy = 0.0;                // -log_score(assignment)
  std::optional<double> lower_bound;  // a proven lower bound on the minimal energy
  /// Pairwise terms that a cut-based method (graph_cut.hpp) replaced by a
  /// submodular upper bound, summed over all its cuts; 0 for every other
  /// method. When it is not 0 the result claims nothing beyond "no worse than
  /// the start": no lower bound, no approximation factor, and graph cut
  /// reports converged = false.
  int truncated_terms = 0;
};

struct MarginalResult : RunStats {
  /// Normalised belief of each variable (cardinality entries).
  std::vector<Eigen::ArrayXd> variable_beliefs;
  /// Normalised belief of each factor, in its table order; empty when the
  /// algorithm does not provide factor beliefs.
  std::vector<Eigen::ArrayXd> factor_beliefs;
  /// Natural log of the partition function (exact, or the method's estimate or
  /// bound); empty when the method has none.
  std::optional<double> log_z;
};

class MapSolver {
 public:
  virtual ~MapSolver() = default;
  virtual std::string name() const = 0;
  virtual MapResult solve(const FactorGraph& graph) const = 0;
  /// The same on a model already in pairwise form. The methods with a pairwise
  /// path (icm, greedy-icm, lbp, trw-s, graph-cut, alpha-expansion,
  /// alpha-beta-swap) solve it without conversion and return what solve() of
  /// model.to_factor_graph() returns (the energy may differ in the last bits:
  /// it is summed in the model's order). This default converts.
  virtual MapResult solve(const PairwiseModel& model) const { return solve(model.to_factor_graph()); }
};

class MarginalSolver {
 public:
  virtual ~MarginalSolver() = default;
  virtual std::string name() const = 0;
  virtual MarginalResult solve(const FactorGraph& graph) const = 0;
};

}  // namespace pgm
