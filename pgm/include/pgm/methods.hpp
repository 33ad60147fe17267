#pragma once
// Inference methods by name: the one place where the command line and file
// formats meet the algorithm classes. Library users may equally construct an
// algorithm class directly with its Options.

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pgm/inference.hpp"

namespace pgm {

enum class Method {
  kBruteForce,      // exhaustive enumeration (tiny models)
  kJunctionTree,    // exact: junction tree / variable elimination
  kIcm,             // iterated conditional modes
  kGreedyIcm,       // ICM, one best flip per step
  kLoopyBp,         // loopy belief propagation (sum-product for marginals, max-product for MAP)
  kTrwS,            // sequential tree-reweighted message passing (MAP + lower bound)
  kGraphCut,        // one s-t minimum cut: exact on binary submodular models
  kAlphaExpansion,  // alpha-expansion moves by graph cuts
  kAlphaBetaSwap,   // alpha-beta swap moves by graph cuts
  kGibbs,           // Gibbs sampling (marginals from samples, best sample as MAP)
  kMeanField,       // naive mean field (marginals, lower bound on log Z)
};

/// Parameters given by name on the command line ("damping" -> "0.5"). Each
/// method reads the keys it knows; an unknown key throws OptionsError naming it.
using MethodParams = std::map<std::string, std::string>;

std::string to_string(Method m);
/// Parses a method name as printed by to_string; throws OptionsError listing
/// the known names.
Method parse_method(std::string_view name);
/// Every method, in enum order.
std::vector<Method> all_methods();

bool supports_map(Method m);
bool supports_marginals(Method m);

/// One line of help: the parameters a method reads, their values and defaults.
std::string describe_params(Method m);

/// A configured solver; throws OptionsError when the method does not support
/// the task or a parameter is unknown or invalid.
std::unique_ptr<MapSolver> make_map_solver(Method m, const MethodParams& params = {});
std::unique_ptr<MarginalSolver> make_marginal_solver(Method m, const MethodParams& params = {});

}  // namespace pgm
