// Flags shared by several subcommands: Algorithm 2's parameters (`run`,
// `evaluate`) and the CRF training objective (`train`, `evaluate`).
#include "cli_main.hpp"
#include "commands.hpp"
#include "flag_checks.hpp"
#include "selection_flags.hpp"
#include "method_help.hpp"
#include "pgm/crf_pipeline.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

namespace anchoring_app {

void add_inference_flags(CLI::App& cmd, InferenceFlags& flags) {
  cmd.add_option("--method,--inference", flags.method,
                 "MAP method of the CRF: " + method_help::map_names() + " (--inference is an older name)")
      ->capture_default_str();
  cmd.add_option("--method-param", flags.params,
                 "Option KEY=VALUE of the --method (repeatable; the options of each method are listed below)");
  cmd.footer(method_help::options_footer("MAP methods (--method) and their options (--method-param KEY=VALUE):",
                                         [](const pgm::MethodCapabilities& c) { return c.map; }));
}

pgm::SolverSpec inference_spec(const InferenceFlags& flags) {
  const pgm::SolverSpec spec = pgm::parse_solver_spec(
      flags.method, method_help::parse_params<cli_main::UsageError>(flags.params, "--method-param"));
  if (!pgm::supports_map(spec.method())) {
    throw pgm::OptionsError("--method " + flags.method +
                            ": does not compute MAP assignments (use one of: " + method_help::map_names() + ")");
  }
  return spec;
}

void add_removal_flags(CLI::App& cmd, anchoring::AnchoringOptions& o) {
  cmd.add_option("--min-points", o.removed_object.min_points, "Algorithm 2 point threshold n")->capture_default_str();
  cmd.add_option("--min-fraction", o.removed_object.min_fraction,
                 "Cap n at this fraction of the box's projected area (pixels)")
      ->capture_default_str();
  cmd.add_option("--inside-margin", o.removed_object.inside_margin, "Algorithm 2 margin inside the box faces (m)")
      ->capture_default_str();
  cmd.add_option("--removal-confirmations", o.removal_confirmations,
                 "Consecutive empty views of an untracked anchor before Destroy")
      ->capture_default_str();
}

void add_world_model_flags(CLI::App& cmd, anchoring::AnchoringOptions& o) {
  cmd.add_option("--lose-after-missed-frames", o.lose_after_missed_frames,
                 "Frames a track id may be missing before its anchor is lost (1 = the paper: at once)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd.add_flag("--no-returning-track-ids{false}", o.reacquire_returning_track_ids,
               "Re-associate a track id that comes back after Lose through the similarity, as a new one");
  cmd.add_flag("--no-negative-evidence{false}", o.negative_evidence.enabled,
               "Never lose or destroy an anchor because its box is seen empty on frames without a cloud");
  cmd.add_option("--lose-after-unseen-views", o.negative_evidence.lose_after_views,
                 "Negative evidence: views of an empty box before a tracked anchor is lost")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd.add_option("--destroy-after-unseen-views", o.negative_evidence.destroy_after_views,
                 "Negative evidence: views of an empty box before an untracked anchor is destroyed")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd.add_option("--hidden-fraction", o.negative_evidence.hidden_fraction,
                 "Negative evidence: a box this much covered by closer detections is hidden, not seen empty")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--view-tolerance", o.view_tolerance,
                 "Untracked anchors are looked for (negative evidence, Algorithm 2) in their box widened by this (m)")
      ->capture_default_str()
      ->check(flag_checks::finite_non_negative());
  cmd.add_flag("--no-merge{false}", o.merge.enabled, "Never merge duplicate anchors");
  cmd.add_option("--merge-distance", o.merge.max_distance, "Merging: largest horizontal centroid distance (m)")
      ->capture_default_str()
      ->check(flag_checks::finite_non_negative());
  cmd.add_option("--merge-similarity", o.merge.max_similarity, "Merging: s(x, a) must be below this (negative = same)")
      ->capture_default_str();
  cmd.add_option("--merge-min-overlap", o.merge.min_overlap,
                 "Merging: intersection over union of the two boxes at least this (0 = not tested)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
}

void add_crf_objective_flags(CLI::App& cmd, CrfObjectiveFlags& flags) {
  cmd.add_option("--unary-mode", flags.unary_mode,
                 "How confidences enter the unary: confidence_features (learnt weights on the log-confidences), "
                 "confidence_scaled (Eq. 7), confidence_prior, linear, or auto (confidence_scaled or "
                 "confidence_features, chosen by inner cross-validation with the strengths)")
      ->capture_default_str()
      ->check(cli_main::accepted_by(pgm::check_unary_mode_choice, "MODE"));
  cmd.add_option("--crf-graphs", flags.crf_graphs,
                 "CRF training graphs: pipeline (built by the system itself), perfect (perfect association) or both")
      ->capture_default_str()
      ->check(CLI::IsMember({"pipeline", "perfect", "both"}));
  cmd.add_option("--crf-sharing", flags.crf_sharing,
                 "CRF edge weights: paper (a full matrix per feature), cooccurrence (a Potts weight per feature and "
                 "a symmetric co-occurrence matrix), or auto (chosen by inner cross-validation)")
      ->capture_default_str()
      ->check(CLI::IsMember({"paper", "cooccurrence", "auto"}));
  const auto auto_or_strength = flag_checks::auto_or_finite_non_negative();
  cmd.add_option("--l2-node", flags.l2_node,
                 "L2 strength on unary weights, or auto (chosen by inner cross-validation over the training scenes)")
      ->capture_default_str()
      ->check(auto_or_strength);
  cmd.add_option("--l2-edge", flags.l2_edge,
                 "L2 strength on pairwise weights, or auto (inner cross-validation, \"no edges\" included)")
      ->capture_default_str()
      ->check(auto_or_strength);
  cmd.add_option("--inner-folds", flags.inner_folds, "Inner cross-validation folds of the L2 selection, at most")
      ->capture_default_str()
      ->check(CLI::Range(2, 1000));
  selection_flags::add(cmd, {flags.select_rule, flags.select_default, flags.select_score, flags.select_marginals},
                       "ICM");
  cmd.add_option("--selection-max-graphs", flags.selection_max_graphs,
                 "Scene graphs an inner fold of the L2 selection trains on, at most, taken evenly (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
}

void apply_crf_objective_flags(const CrfObjectiveFlags& flags, anchoring::AnchoringTrainingOptions& options) {
  if (flags.unary_mode == "auto") {
    options.unary_modes = {pgm::UnaryMode::kConfidenceScaled, pgm::UnaryMode::kConfidenceFeatures};
  } else {
    options.unary_modes = {pgm::parse_unary_mode(flags.unary_mode)};
  }
  options.graphs = anchoring::parse_crf_training_graphs(flags.crf_graphs);
  if (flags.crf_sharing == "auto") {
    options.sharing = {anchoring::CrfSharing::kPaper, anchoring::CrfSharing::kCooccurrence};
  } else {
    options.sharing = {anchoring::parse_crf_sharing(flags.crf_sharing)};
  }
  const bool node_auto = flags.l2_node == "auto";
  const bool edge_auto = flags.l2_edge == "auto";
  if (!node_auto) options.objective.l2_node = std::stod(flags.l2_node);
  if (!edge_auto) options.objective.l2_edge = std::stod(flags.l2_edge);
  if (!node_auto && !edge_auto && options.unary_modes.size() == 1) {
    if (options.sharing.size() > 1) throw std::invalid_argument("--crf-sharing auto needs --l2-edge auto");
    options.selection.reset();
    return;
  }
  pgm::SelectionOptions so = anchoring::default_crf_selection();
  so.folds = flags.inner_folds;
  so.max_graphs = flags.selection_max_graphs;
  so.rule = pgm::parse_selection_rule(flags.select_rule);
  so.score = pgm::parse_selection_score(flags.select_score);
  so.default_strengths = flags.select_default;
  so.marginal_method = pgm::parse_method(flags.select_marginals);
  so.num_threads = options.objective.num_threads;
  options.selection =
      anchoring::with_fixed_strengths(so, node_auto ? std::nullopt : std::optional(options.objective.l2_node),
                                      edge_auto ? std::nullopt : std::optional(options.objective.l2_edge));
}

}  // namespace anchoring_app

namespace anchoring_app {

void print_crf_selection(const std::optional<pgm::SelectionResult>& selection, double l2_node, double l2_edge) {
  // Strengths in their shortest exact form, as `pgm train` prints them.
  const auto text = [](double v) { return v == pgm::kNoEdges ? std::string("no edges") : flag_checks::number_text(v); };
  if (selection && selection->chosen >= 0) {
    const bool with_se = selection->rule != pgm::SelectionRule::kBest;
    const bool log_loss = selection->score == pgm::SelectionScore::kLogLoss;
    const std::string scored =
        selection->solver + " accuracy" +
        (log_loss ? " and log-loss of " + selection->marginal_solver + " marginals" : std::string()) +
        (with_se ? ", rule " + pgm::to_string(selection->rule) : std::string());
    std::printf(
        "CRF chosen by inner cross-validation (inner folds: %s%s; %s, %.1f s):\n", selection->scheme.c_str(),
        selection->scheme == "leave-one-group-out" ? (", " + std::to_string(selection->folds) + " folds").c_str() : "",
        scored.c_str(), selection->seconds);
    int width = 13;  // the variant column: as wide as its longest name
    for (const pgm::SelectionCandidate& c : selection->candidates)
      width = std::max(width, static_cast<int>(c.variant.size()));
    for (std::size_t k = 0; k < selection->candidates.size(); ++k) {
      const pgm::SelectionCandidate& c = selection->candidates[k];
      std::printf("  %s %-*s l2_node %-10s l2_edge %-10s accuracy %.4f (%d / %d)",
                  static_cast<int>(k) == selection->chosen ? "*" : " ", width,
                  c.variant.empty() ? "(local)" : c.variant.c_str(), text(c.l2_node).c_str(), text(c.l2_edge).c_str(),
                  c.accuracy(), c.correct, c.total);
      if (log_loss) std::printf("  log-loss %.4f", c.log_loss());
      if (with_se) std::printf("  se %.4f", c.standard_error(selection->score));
      std::printf("\n");
    }
  } else if (selection) {
    std::printf("CRF L2 strengths not selected: %s\n", selection->note.c_str());
  }
  std::printf("CRF L2 strengths: node %s, edge %s\n", text(l2_node).c_str(), text(l2_edge).c_str());
}

}  // namespace anchoring_app
