#pragma once
// Comparing MAP methods on a CRF dataset at the command line: the --methods
// list and --param specs, the table and per-class reports printed by
// `pgm evaluate`, and their JSON form. The runs themselves are
// pgm::evaluate_methods (pgm/evaluation.hpp).

#include <ostream>
#include <span>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "pgm/evaluation.hpp"
#include "pgm/methods.hpp"

namespace pgm_app {

/// The method flags of `pgm evaluate` and `pgm crossval`: --methods a,b,c
/// (or --method NAME), --param KEY=VALUE / METHOD:KEY=VALUE, --json FILE.
struct MethodFlags {
  std::string methods;
  std::string method;
  std::vector<std::string> params;
  std::string json;

  /// The comma-separated list the flags name (icm when none).
  std::string list() const { return !method.empty() ? method : !methods.empty() ? methods : "icm"; }
};
/// Adds the flags to `cmd`; `json_help` describes what --json writes.
void add_method_flags(CLI::App& cmd, MethodFlags& flags, const std::string& json_help);

/// Methods of a comma-separated list of registry names ("icm,junction-tree"),
/// in the order given. Throws pgm::OptionsError for an unknown name (listing
/// the known ones), std::invalid_argument for an empty list or a name given
/// twice.
std::vector<pgm::Method> parse_method_list(const std::string& list);

/// The parameters of `--param` specs that method `m` gets: "KEY=VALUE" goes to
/// every method, "METHOD:KEY=VALUE" to METHOD only. Throws
/// std::invalid_argument for a spec without KEY=VALUE, or one naming a METHOD
/// that is unknown or not in `methods`.
pgm::MethodParams method_params_for(pgm::Method m, std::span<const pgm::Method> methods,
                                    std::span<const std::string> specs);

/// One configured MAP solver per method, named by pgm::to_string, with the
/// parameters of method_params_for. Throws pgm::OptionsError for a method
/// without MAP inference or a parameter it does not know.
std::vector<pgm::NamedMapSolver> make_map_solvers(std::span<const pgm::Method> methods,
                                                  std::span<const std::string> param_specs);

/// One line per method: accuracy, macro F1, mean energy of the predicted
/// assignment, inference time per graph in microseconds; "-" for accuracy and
/// F1 when no node was labelled.
void print_method_table(std::ostream& out, std::span<const pgm::MethodScores> scores);

/// For each method, a "method NAME" line and the per-class report of each
/// node type that has scored nodes.
void print_method_reports(std::ostream& out, std::span<const pgm::MethodScores> scores);

/// One method as JSON (docs/pgm/cli.md, "pgm evaluate"): method, graphs,
/// nodes scored, accuracy and macro_f1 (null when no node was labelled),
/// per_class {CLASS: {precision, recall, f1, support}} (keys "TYPE/CLASS"
/// when the model has several node types), node_types (per type: accuracy,
/// macro_f1, per_class, confusion), mean_energy, seconds_per_graph.
nlohmann::ordered_json method_scores_json(const pgm::MethodScores& scores);
/// The array of the above, in order.
nlohmann::ordered_json method_scores_json(std::span<const pgm::MethodScores> scores);

/// Writes `doc` (indented by 2, with a final newline) to `path` ("-": stdout)
/// through pgm::OutputFile.
void write_json(const std::string& path, const nlohmann::ordered_json& doc);

}  // namespace pgm_app
