#pragma once
// Flags shared by `pgm train` and `pgm crossval`, bound to the library's
// pgm::CrfTrainOptions (pgm/crf_pipeline.hpp: how a model is built from a
// dataset's schema, how its L2 strengths are chosen and how it is trained),
// plus the progress and report printing shared with `pgm evaluate`.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <ostream>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_main.hpp"
#include "flag_checks.hpp"
#include "selection_flags.hpp"
#include "pgm/crf_pipeline.hpp"
#include "pgm/evaluation.hpp"
#include "pgm/selection_result.hpp"

namespace pgm_app {

/// The flags of `pgm train` and `pgm crossval`: the library's options (whose
/// defaults the flags show) and whether progress goes to stderr.
struct CrfTrainFlags {
  pgm::CrfTrainOptions options;
  bool quiet = false;
};

inline void add_crf_train_flags(CLI::App& cmd, CrfTrainFlags& flags) {
  pgm::CrfTrainOptions& f = flags.options;
  cmd.add_option("--unary-mode", f.unary_mode,
                 "How confidences enter the unary: linear (Eq. 2), confidence_scaled (Eq. 7), confidence_prior, "
                 "confidence_features (learnt weights on the log-confidences), or auto (confidence_scaled or "
                 "confidence_features, chosen by inner cross-validation with the strengths)")
      ->capture_default_str()
      ->check(cli_main::accepted_by(pgm::check_unary_mode_choice,
                                    "auto|linear|confidence_scaled|confidence_prior|confidence_features"));
  cmd.add_flag("--node-bias,!--no-node-bias", f.node_bias,
               "Add a bias feature to every node type (a learnt class prior); on by default");
  cmd.add_flag("--edge-bias,!--no-edge-bias", f.edge_bias,
               "Add a bias feature to every edge type (the class co-occurrence matrix); on by default");
  cmd.add_option("--ties", f.default_tie,
                 "Weight tie of every edge feature: potts, full, symmetric or diagonal (edge types whose ends have "
                 "different classes get full)")
      ->capture_default_str()
      ->check(cli_main::accepted_by(pgm::parse_tie_kind, "potts|full|symmetric|diagonal"));
  cmd.add_option("--bias-tie", f.bias_tie,
                 "Weight tie of the edge bias (the class co-occurrence matrix): symmetric, full, diagonal or potts")
      ->capture_default_str()
      ->check(cli_main::accepted_by(pgm::parse_tie_kind, "symmetric|full|diagonal|potts"));
  cmd.add_option("--tie", f.ties,
                 "Tie of one edge feature, NAME=KIND (full, symmetric, diagonal) or NAME=transpose:OTHER; repeatable");
  cmd.add_flag("--no-standardize", f.no_standardize, "Use raw features (no standardisation learnt from the data)");
  cmd.add_flag("--unary-only", f.unary_only, "Drop all edges: local features only");
  cmd.add_option_function<double>(
         "--l2", [&f](const double& v) { f.l2 = v; },
         "L2 strength for node and edge weights (overrides --l2-node and --l2-edge; no selection)")
      ->check(flag_checks::finite_non_negative());
  const auto auto_or_strength = flag_checks::auto_or_finite_non_negative();
  cmd.add_option("--l2-node", f.l2_node, "L2 strength for node weights, or auto (chosen by inner cross-validation)")
      ->capture_default_str()
      ->check(auto_or_strength);
  cmd.add_option("--l2-edge", f.l2_edge,
                 "L2 strength for edge weights, or auto (chosen by inner cross-validation, \"no edges\" included)")
      ->capture_default_str()
      ->check(auto_or_strength);
  cmd.add_option("--select-ties", f.select_ties,
                 "Edge tie variants the selection chooses among, KIND or KIND/BIASKIND (e.g. full,potts/symmetric); "
                 "needs --l2-edge auto")
      ->delimiter(',');
  cmd.add_option("--inner-folds", f.inner_folds, "Inner cross-validation folds of the selection, at most")
      ->capture_default_str()
      ->check(CLI::Range(2, 1000));
  cmd.add_option("--select-by", f.select_by, "MAP method scoring the selection's candidates")->default_str("icm");
  selection_flags::add(cmd, {f.select_rule, f.select_default, f.select_score, f.select_marginals}, "MAP",
                       "the --select-by method when it computes marginals, else lbp");
  cmd.add_option("--l2-grid-node", f.grid_l2_node, "Grid of node L2 strengths for the selection (comma-separated)")
      ->delimiter(',')
      ->check(flag_checks::finite_non_negative());
  cmd.add_option("--l2-grid-edge", f.grid_l2_edge, "Grid of edge L2 strengths for the selection (comma-separated)")
      ->delimiter(',')
      ->check(flag_checks::finite_non_negative());
  cmd.add_option("--objective", f.objective,
                 "Training objective: pseudo-likelihood, likelihood, bethe, trw, max-margin")
      ->capture_default_str();
  cmd.add_option("--max-clique-states", f.max_clique_states,
                 "likelihood (and max-margin with junction-tree): largest junction-tree clique, in states")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd.add_option("--loss-augmented-method", f.loss_augmented_method,
                 "max-margin: MAP method of the loss-augmented problem")
      ->capture_default_str();
  cmd.add_option("--class-weights", f.class_weights, "none, or inverse (inverse class frequency)")
      ->capture_default_str();
  cmd.add_option("--algorithm", f.algorithm, "NLopt algorithm: lbfgs, tnewton, varmetric, mma, ccsaq")
      ->capture_default_str();
  cmd.add_option("--ftol-rel", f.ftol_rel, "Relative objective tolerance (0 disables)")->capture_default_str();
  cmd.add_option("--max-evaluations", f.max_evaluations, "Objective evaluations at most (0: no limit)")
      ->capture_default_str();
  cmd.add_option("--max-seconds", f.max_seconds, "Training time limit per model in seconds (0: none)")
      ->capture_default_str();
  cmd.add_option("--threads", f.threads, "Threads for the objective (0: all cores)")->capture_default_str();
  cmd.add_flag("--quiet,-q", flags.quiet, "No progress output on stderr");
}

/// The training progress callback of the flags: none with --quiet, else
/// lines on stderr prefixed by `label`, throttled to the first evaluations
/// and then about five lines per second.
inline pgm::TrainingCallback progress_printer(const CrfTrainFlags& flags, const std::string& label) {
  if (flags.quiet) return {};
  return pgm::progress_line_printer(std::cerr, label);
}

/// A strength as printed: "no edges" for the local model, else as the flags
/// take it.
inline std::string strength_text(double v) {
  if (v == pgm::kNoEdges) return "no edges";
  std::ostringstream s;
  s << v;
  return s.str();
}

/// One line per candidate of a selection, then the choice.
inline void print_selection(std::ostream& out, const std::string& label, const pgm::SelectionResult& r) {
  if (r.chosen < 0) {
    out << label << "selection: " << r.note << '\n';
    return;
  }
  out << label << "selection (inner folds: " << r.scheme
      << (r.scheme == "leave-one-group-out" ? ", " + std::to_string(r.folds) + " folds" : std::string())
      << "; scored by " << r.solver << " accuracy"
      << (r.score == pgm::SelectionScore::kLogLoss ? " and log-loss of " + r.marginal_solver + " marginals"
                                                   : std::string())
      << (r.rule == pgm::SelectionRule::kBest ? std::string() : ", rule " + pgm::to_string(r.rule)) << ", "
      << std::fixed << std::setprecision(2) << r.seconds << " s):\n"
      << std::defaultfloat;
  const bool with_se = r.rule != pgm::SelectionRule::kBest;
  int width = 18;  // the variant column: as wide as its longest name
  for (const pgm::SelectionCandidate& c : r.candidates) width = std::max(width, static_cast<int>(c.variant.size()));
  for (std::size_t k = 0; k < r.candidates.size(); ++k) {
    const pgm::SelectionCandidate& c = r.candidates[k];
    char buf[512];
    std::snprintf(buf, sizeof buf, "%s  %s %-*s l2_node %-8s l2_edge %-9s accuracy %.4f (%d / %d)", label.c_str(),
                  static_cast<int>(k) == r.chosen ? "*" : " ", width, c.variant.empty() ? "(local)" : c.variant.c_str(),
                  strength_text(c.l2_node).c_str(), strength_text(c.l2_edge).c_str(), c.accuracy(), c.correct, c.total);
    out << buf;
    if (r.score == pgm::SelectionScore::kLogLoss) {
      std::snprintf(buf, sizeof buf, "  log-loss %.4f", c.log_loss());
      out << buf;
    }
    if (with_se) {
      std::snprintf(buf, sizeof buf, "  se %.4f", c.standard_error(r.score));
      out << buf;
    }
    out << '\n';
  }
}

inline void print_summary(std::ostream& out, const std::string& label, const pgm::TrainingSummary& s) {
  if (s.selection) print_selection(out, label, *s.selection);
  out << label << "training: " << s.objective << ", " << s.algorithm << ", " << s.termination << ", " << s.iterations
      << " iterations, " << s.evaluations << " evaluations, objective " << std::setprecision(8) << s.initial_objective
      << " -> " << s.final_objective << ", |grad| " << std::setprecision(3) << s.gradient_norm << ", " << std::fixed
      << std::setprecision(2) << s.seconds << " s, " << s.num_parameters << " weights, " << s.num_graphs
      << " graphs, l2_node " << std::defaultfloat << strength_text(s.l2_node) << ", l2_edge "
      << strength_text(s.l2_edge) << '\n';
}

inline void print_report(std::ostream& out, const std::string& node_type, const pgm::ClassificationReport& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "node type %s: accuracy %.4f (%d / %d), macro F1 %.4f\n", node_type.c_str(),
                r.accuracy, r.correct, r.total, r.macro_f1);
  out << buf;
  std::size_t width = 5;
  for (const auto& c : r.classes) width = std::max(width, c.size());
  std::snprintf(buf, sizeof buf, "  %-*s %9s %9s %9s %8s\n", static_cast<int>(width), "class", "precision", "recall",
                "f1", "support");
  out << buf;
  for (std::size_t c = 0; c < r.classes.size(); ++c) {
    std::snprintf(buf, sizeof buf, "  %-*s %9.4f %9.4f %9.4f %8d\n", static_cast<int>(width), r.classes[c].c_str(),
                  r.precision[c], r.recall[c], r.f1[c], r.support[c]);
    out << buf;
  }
  out << "  confusion (rows: true class, columns: predicted, in class order)\n";
  for (Eigen::Index t = 0; t < r.confusion.rows(); ++t) {
    std::snprintf(buf, sizeof buf, "  %-*s", static_cast<int>(width), r.classes[static_cast<std::size_t>(t)].c_str());
    out << buf;
    for (Eigen::Index p = 0; p < r.confusion.cols(); ++p) {
      std::snprintf(buf, sizeof buf, " %6d", r.confusion(t, p));
      out << buf;
    }
    out << '\n';
  }
}

}  // namespace pgm_app
