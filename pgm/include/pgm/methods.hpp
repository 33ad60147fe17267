#pragma once
// The method registry: every inference method by name, with what it can do
// (MAP, marginals, log Z, bounds, the models it takes, where it is exact) and
// its typed options. It is the one place where the command line and file
// formats meet the algorithm classes; help texts, `pgm methods`, the docs'
// method table, `pgm compare`'s skips and the conformance test's expectations
// are derived from it. Library users may equally construct an algorithm class
// directly with its Options.
//
// Each method has one registry entry in methods.cpp: its name, summary,
// capabilities and a bind function that walks its Options fields. The
// parser, the printer and the describer all walk that one function, and the
// defaults they report are read from a default-constructed Options, so no
// default is written twice.

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "pgm/alpha_beta_swap.hpp"
#include "pgm/alpha_expansion.hpp"
#include "pgm/brute_force.hpp"
#include "pgm/gibbs.hpp"
#include "pgm/graph_cut.hpp"
#include "pgm/greedy_icm.hpp"
#include "pgm/icm.hpp"
#include "pgm/inference.hpp"
#include "pgm/junction_tree.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/mean_field.hpp"
#include "pgm/trw_s.hpp"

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

/// Where a method's results are exact.
enum class Exactness {
  kNever,         // no exactness claim (approximate or local)
  kOnTrees,       // exact on tree- and forest-structured models
  kOnSubmodular,  // exact on binary pairwise submodular models (graph cut)
  kAlways,        // exact on every model it accepts
};
std::string to_string(Exactness e);  // "no" | "trees" | "submodular" | "always"

/// What a method computes and which models it takes.
struct MethodCapabilities {
  bool map = false;            // make_map_solver works: an assignment and its energy
  bool marginals = false;      // make_marginal_solver works: variable beliefs
  bool log_z = false;          // marginals come with MarginalResult::log_z
  bool log_z_bound = false;    // ... and that log Z is a lower bound on the true one
  bool lower_bound = false;    // MAP results carry a proven lower bound on the minimal energy
  bool pairwise_only = false;  // refuses factors of more than two variables (ModelError)
  bool binary_only = false;    // refuses variables of more than two labels (ModelError)
  Exactness exact = Exactness::kNever;
};

enum class OptionKind { kInteger, kReal, kBoolean, kChoice };
std::string to_string(OptionKind k);  // "integer" | "real" | "boolean" | "choice"

/// One option of a method, as `key=value` on the command line.
struct OptionInfo {
  std::string name;
  OptionKind kind = OptionKind::kInteger;
  /// The default, in the form the option parses (read from a
  /// default-constructed Options).
  std::string default_value;
  std::string help;
  /// kChoice: the values it accepts; empty otherwise.
  std::vector<std::string> choices;
};

/// The registry entry of a method.
struct MethodInfo {
  Method method = Method::kIcm;
  std::string name;
  std::string summary;  // one line
  MethodCapabilities capabilities;
  std::vector<OptionInfo> options;
};

/// The registry entry of `m` (built on each call).
MethodInfo method_info(Method m);
/// Every entry, in enum order.
std::vector<MethodInfo> method_infos();

std::string to_string(Method m);
/// Parses a method name as printed by to_string; throws OptionsError listing
/// the known names.
Method parse_method(std::string_view name);
/// Every method, in enum order.
std::vector<Method> all_methods();

bool supports_map(Method m);
bool supports_marginals(Method m);

/// One line of help: each option as key=VALUES (default), comma-separated.
std::string describe_params(Method m);

/// The options of one method, typed: the Options struct of its class.
/// (alpha-expansion and alpha-beta-swap share MoveMakingOptions.)
using SolverOptions =
    std::variant<BruteForceOptions, JunctionTreeOptions, IcmOptions, GreedyIcmOptions, LoopyBpOptions, TrwS::Options,
                 GraphCut::Options, MoveMakingOptions, Gibbs::Options, MeanField::Options>;

/// A method and its options: what a caller holds instead of a name and a
/// string map. The options' alternative is always the one of `method`.
class SolverSpec {
 public:
  /// ICM with its default options.
  SolverSpec();
  /// `m` with its default options.
  explicit SolverSpec(Method m);
  /// `m` with `options`; throws OptionsError when the alternative is not
  /// the one of `m`.
  SolverSpec(Method m, SolverOptions options);

  Method method() const { return method_; }
  const SolverOptions& options() const { return options_; }
  /// The options as their struct; throws std::bad_variant_access for another
  /// method's struct.
  template <class Options>
  const Options& options_as() const {
    return std::get<Options>(options_);
  }
  template <class Options>
  Options& options_as() {
    return std::get<Options>(options_);
  }

  /// Throws OptionsError (with the method name in front) when the options do
  /// not validate.
  void validate() const;

 private:
  Method method_;
  SolverOptions options_;
};

/// The method `name` with `params` read into its Options (unset options keep
/// their defaults). Throws OptionsError naming the method and the option for
/// an unknown method, an unknown option, a value of the wrong kind or a value
/// its Options reject.
SolverSpec parse_solver_spec(std::string_view name, const MethodParams& params);
SolverSpec parse_solver_spec(Method method, const MethodParams& params);
/// The same from the printed form "NAME key=value key=value ..." (blanks
/// between the items).
SolverSpec parse_solver_spec(std::string_view text);
/// Every option of the spec as key -> value, in the form they parse.
MethodParams to_params(const SolverSpec& spec);
/// "NAME key=value ..." with every option, in registry order; parses back
/// to an equal spec.
std::string to_string(const SolverSpec& spec);

/// A configured solver; throws OptionsError when the method does not support
/// the task or a parameter is unknown or invalid.
std::unique_ptr<MapSolver> make_map_solver(const SolverSpec& spec);
std::unique_ptr<MarginalSolver> make_marginal_solver(const SolverSpec& spec);
std::unique_ptr<MapSolver> make_map_solver(Method m, const MethodParams& params = {});
std::unique_ptr<MarginalSolver> make_marginal_solver(Method m, const MethodParams& params = {});

}  // namespace pgm
