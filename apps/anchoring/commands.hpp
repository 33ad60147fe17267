#pragma once
// Subcommands of the `anchoring` program. Each lives in its own source file
// and adds itself to the CLI11 application; main.cpp only calls these.

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "flag_checks.hpp"

#include "anchoring/anchoring_system.hpp"
#include "anchoring/blackboard.hpp"
#include "anchoring/training.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/crf_pipeline.hpp"
#include "pgm/pseudo_likelihood.hpp"

namespace anchoring_app {

// anchoring simulate --out DIR [--scenes N] [--seed S] [options] (simulate_command.cpp).
void add_simulate_command(CLI::App& app);
// anchoring inspect RECORDING... (inspect_command.cpp).
void add_inspect_command(CLI::App& app);

// anchoring blackboard FILE objects|history|changes|export|import|check (blackboard_command.cpp).
void add_blackboard_command(CLI::App& app);
// The --blackboard flags of `anchoring run`: add_blackboard_flags(*run, flags) when building
// the command, then `auto bb = open_blackboard(flags);` (empty without --blackboard) and
// `bb->synchronize(changes)` once per frame.
struct BlackboardFlags {
  std::string path;                        // --blackboard FILE; empty = no blackboard
  anchoring::Blackboard::Options options;  // thresholds and timeout
};
void add_blackboard_flags(CLI::App& run, BlackboardFlags& flags);
std::optional<anchoring::Blackboard> open_blackboard(const BlackboardFlags& flags);

// anchoring train RECORDINGS... --out MODEL (train_command.cpp).
void add_train_command(CLI::App& app);
// anchoring run RECORDING --model MODEL --out DIR (run_command.cpp).
void add_run_command(CLI::App& app);

// anchoring evaluate DATASET_DIR --out DIR (evaluate_command.cpp).
void add_evaluate_command(CLI::App& app);

// --min-points, --min-fraction, --inside-margin, --removal-confirmations (option_flags.cpp).
void add_removal_flags(CLI::App& cmd, anchoring::AnchoringOptions& options);
// Life cycle, negative evidence and merging (`run`, `evaluate`).
void add_world_model_flags(CLI::App& cmd, anchoring::AnchoringOptions& options);
// --method NAME and --method-param KEY=VALUE (`run`, `evaluate`): the CRF's
// MAP method and its options, with help derived from the method registry.
struct InferenceFlags {
  std::string method = pgm::to_string(anchoring::AnchoringOptions{}.inference.method());
  std::vector<std::string> params;
};
void add_inference_flags(CLI::App& cmd, InferenceFlags& flags);
/// The method and options the flags name; throws pgm::OptionsError naming the
/// method and the option, cli_main::UsageError for an item without '='.
pgm::SolverSpec inference_spec(const InferenceFlags& flags);
/// The library's training defaults, which the flags' defaults read.
inline const anchoring::AnchoringTrainingOptions& default_training_options() {
  static const anchoring::AnchoringTrainingOptions defaults;
  return defaults;
}
// --unary-mode, --l2-node, --l2-edge; the mode is auto or a pgm::UnaryMode name
// (pgm::check_unary_mode_choice).
struct CrfObjectiveFlags {
  std::string unary_mode = pgm::kDefaultUnaryMode;  // both modes of AnchoringTrainingOptions::unary_modes
  std::string crf_graphs = anchoring::to_string(default_training_options().graphs);
  std::string crf_sharing = anchoring::to_string(default_training_options().sharing.front());
  // A number, or auto (inner cross-validation, the default shared with `pgm
  // train`: pgm::kDefaultL2Strength).
  std::string l2_node = pgm::kDefaultL2Strength;
  std::string l2_edge = pgm::kDefaultL2Strength;
  int inner_folds = pgm::SelectionOptions{}.folds;
  std::string select_rule = pgm::to_string(anchoring::default_crf_selection().rule);
  pgm::DefaultStrengths select_default = anchoring::default_crf_selection().default_strengths;
  std::string select_score = pgm::to_string(anchoring::default_crf_selection().score);
  std::string select_marginals = pgm::to_string(anchoring::default_crf_selection().marginal_method);
  int selection_max_graphs = anchoring::default_crf_selection().max_graphs;
};
void add_crf_objective_flags(CLI::App& cmd, CrfObjectiveFlags& flags);
/// Stores the parsed flags in `options` (unary mode, graphs, L2 strengths or
/// their selection).
void apply_crf_objective_flags(const CrfObjectiveFlags& flags, anchoring::AnchoringTrainingOptions& options);
/// Prints the L2 strengths the CRF was trained with and, when they were
/// selected, the selection's candidates and scores.
void print_crf_selection(const std::optional<pgm::SelectionResult>& selection, double l2_node, double l2_edge);

// anchoring import-kth DIR --out DATASET [--context-range R] (import_kth_command.cpp).
void add_import_kth_command(CLI::App& app);
// anchoring export-crfd RECORDINGS... --out DATASET [--model MODEL] (export_crfd_command.cpp).
void add_export_crfd_command(CLI::App& app);

// anchoring import-bag BAG --out DIR (import_bag_command.cpp) and anchoring export-bag
// RECORDING --out BAG (export_bag_command.cpp): ROS 1 bags (docs/anchoring/ros-bags.md).
void add_import_bag_command(CLI::App& app);
void add_export_bag_command(CLI::App& app);

}  // namespace anchoring_app
