#pragma once
// Flags shared by `pgm train` and `pgm crossval`: how a model is built from a
// dataset's schema (unary mode, biases, ties), how its L2 strengths are
// chosen (given, or by inner cross-validation: "auto") and how it is
// trained, plus the report printing shared with `pgm evaluate`.

#include <algorithm>
#include <chrono>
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

#include "flag_checks.hpp"
#include "pgm/crf_dataset.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/crf_trainer.hpp"
#include "pgm/evaluation.hpp"
#include "pgm/methods.hpp"
#include "pgm/model_selection.hpp"
#include "pgm/pseudo_likelihood.hpp"

namespace pgm_app {

struct CrfTrainFlags {
  std::string unary_mode = "confidence_scaled";
  // Defaults from the study on shelf datasets of seeds 1 and 2
  // (docs/pgm/training.md, "Parameter sharing"): a class prior, a symmetric
  // class co-occurrence matrix, and one Potts weight per edge feature.
  bool node_bias = true;
  bool edge_bias = true;
  std::string default_tie = "potts";
  std::string bias_tie = "symmetric";
  std::vector<std::string> ties;  // NAME=KIND or NAME=transpose:SOURCE
  bool no_standardize = false;
  bool unary_only = false;
  std::optional<double> l2;  // both strengths at once; empty = --l2-node and --l2-edge apply
  std::string l2_node = "auto";  // a number, or "auto" (inner cross-validation)
  std::string l2_edge = "auto";
  std::vector<std::string> select_ties;  // variants: KIND or KIND/BIASKIND
  int inner_folds = 5;
  std::string select_by = "icm";
  std::vector<double> grid_l2_node;  // empty: the library's grid
  std::vector<double> grid_l2_edge;
  std::string objective = "pseudo-likelihood";
  std::uint64_t max_clique_states = pgm::ObjectiveOptions{}.max_clique_states;
  std::string loss_augmented_method = pgm::ObjectiveOptions{}.loss_augmented_method;
  std::string class_weights = "none";
  std::string algorithm = "lbfgs";
  double ftol_rel = 1e-7;
  int max_evaluations = 1000;
  double max_seconds = 0.0;
  int threads = 0;
  bool quiet = false;
};

inline void add_crf_train_flags(CLI::App& cmd, CrfTrainFlags& f) {
  cmd.add_option("--unary-mode", f.unary_mode,
                 "How confidences enter the unary: linear (Eq. 2), confidence_scaled (Eq. 7), confidence_prior")
      ->capture_default_str();
  cmd.add_flag("--node-bias,!--no-node-bias", f.node_bias,
               "Add a bias feature to every node type (a learnt class prior); on by default");
  cmd.add_flag("--edge-bias,!--no-edge-bias", f.edge_bias,
               "Add a bias feature to every edge type (the class co-occurrence matrix); on by default");
  cmd.add_option("--ties", f.default_tie,
                 "Weight tie of every edge feature: potts, full, symmetric or diagonal (edge types whose ends have "
                 "different classes get full)")
      ->capture_default_str();
  cmd.add_option("--bias-tie", f.bias_tie,
                 "Weight tie of the edge bias (the class co-occurrence matrix): symmetric, full, diagonal or potts")
      ->capture_default_str();
  cmd.add_option("--tie", f.ties,
                 "Tie of one edge feature, NAME=KIND (full, symmetric, diagonal) or NAME=transpose:OTHER; repeatable");
  cmd.add_flag("--no-standardize", f.no_standardize, "Use raw features (no standardisation learnt from the data)");
  cmd.add_flag("--unary-only", f.unary_only, "Drop all edges: local features only");
  cmd.add_option_function<double>(
         "--l2", [&f](const double& v) { f.l2 = v; },
         "L2 strength for node and edge weights (overrides --l2-node and --l2-edge; no selection)")
      ->check(flag_checks::finite_non_negative());
  const auto auto_or_strength = flag_checks::auto_or_finite_non_negative();
  cmd.add_option("--l2-node", f.l2_node,
                 "L2 strength for node weights, or auto (chosen by inner cross-validation)")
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
  cmd.add_option("--select-by", f.select_by, "MAP method scoring the selection's candidates")->capture_default_str();
  cmd.add_option("--l2-grid-node", f.grid_l2_node, "Grid of node L2 strengths for the selection (comma-separated)")
      ->delimiter(',')
      ->check(flag_checks::finite_non_negative());
  cmd.add_option("--l2-grid-edge", f.grid_l2_edge, "Grid of edge L2 strengths for the selection (comma-separated)")
      ->delimiter(',')
      ->check(flag_checks::finite_non_negative());
  cmd.add_option("--objective", f.objective, "Training objective: pseudo-likelihood, likelihood, bethe, trw, max-margin")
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
  cmd.add_flag("--quiet", f.quiet, "No progress output on stderr");
}

/// The model a dataset's schema gets under the flags (zero weights), with
/// `tie` / `bias_tie` in place of --ties / --bias-tie when given.
inline pgm::CrfModel build_model(const pgm::CrfSchema& schema, const CrfTrainFlags& f, const std::string& tie = {},
                                 const std::string& bias_tie = {}) {
  const pgm::UnaryMode mode = pgm::parse_unary_mode(f.unary_mode);
  std::vector<pgm::NodeType> nts = schema.node_types;
  for (pgm::NodeType& nt : nts) {
    nt.bias = f.node_bias;
    nt.unary_mode = mode;
  }
  std::vector<pgm::EdgeType> ets;
  if (!f.unary_only) ets = schema.edge_types;
  const pgm::TieKind def = pgm::parse_tie_kind(tie.empty() ? f.default_tie : tie);
  if (def == pgm::TieKind::kTranspose) throw std::invalid_argument("--ties: transpose needs a source feature; use --tie");
  const std::string bias_name = !bias_tie.empty() ? bias_tie : !tie.empty() ? tie : f.bias_tie;
  // Ties that need the same classes at both ends fall back to full where
  // an edge type joins node types of different classes.
  const auto fitting = [&](pgm::TieKind k, const pgm::EdgeType& et) {
    if (k == pgm::TieKind::kFull) return k;
    const auto& c1 = schema.node_types[static_cast<std::size_t>(et.first)].classes;
    const auto& c2 = schema.node_types[static_cast<std::size_t>(et.second)].classes;
    return c1.size() == c2.size() ? k : pgm::TieKind::kFull;
  };
  const pgm::TieKind bias_kind = bias_name.empty() ? def : pgm::parse_tie_kind(bias_name);
  if (bias_kind == pgm::TieKind::kTranspose) throw std::invalid_argument("--bias-tie: transpose is not a bias tie");
  std::vector<bool> used(f.ties.size(), false);
  for (pgm::EdgeType& et : ets) {
    et.bias = f.edge_bias;
    const int nf = et.num_effective_features();
    et.ties.assign(static_cast<std::size_t>(nf), pgm::WeightTie{fitting(def, et), -1});
    if (et.bias) et.ties.back() = pgm::WeightTie{fitting(bias_kind, et), -1};
    for (std::size_t k = 0; k < f.ties.size(); ++k) {
      const std::string& spec = f.ties[k];
      const auto eq = spec.find('=');
      if (eq == std::string::npos) throw std::invalid_argument("--tie '" + spec + "': expected NAME=KIND");
      const std::string name = spec.substr(0, eq);
      std::string kind = spec.substr(eq + 1);
      std::string source;
      if (const auto colon = kind.find(':'); colon != std::string::npos) {
        source = kind.substr(colon + 1);
        kind = kind.substr(0, colon);
      }
      for (int g = 0; g < nf; ++g) {
        if (et.feature_name(g) != name) continue;
        pgm::WeightTie tie{pgm::parse_tie_kind(kind), -1};
        if (tie.kind == pgm::TieKind::kTranspose) {
          for (int s = 0; s < nf; ++s)
            if (et.feature_name(s) == source) tie.source = s;
          if (tie.source < 0)
            throw std::invalid_argument("--tie '" + spec + "': edge type '" + et.name + "' has no feature '" + source + "'");
        }
        et.ties[static_cast<std::size_t>(g)] = tie;
        used[k] = true;
      }
    }
  }
  for (std::size_t k = 0; k < f.ties.size(); ++k)
    if (!used[k] && !f.unary_only)
      throw std::invalid_argument("--tie '" + f.ties[k] + "': no edge type has that feature");
  return pgm::CrfModel(std::move(nts), std::move(ets));
}

inline pgm::ObjectiveOptions objective_options(const CrfTrainFlags& f, const pgm::CrfModel& model,
                                                      std::span<const pgm::LabelledCrfGraph> graphs) {
  pgm::ObjectiveOptions o;
  o.kind = pgm::parse_objective_kind(f.objective);
  o.max_clique_states = f.max_clique_states;
  o.loss_augmented_method = f.loss_augmented_method;
  // With "auto" these are only the fallback when selection is impossible.
  o.l2_node = f.l2.value_or(f.l2_node == "auto" ? 1e-3 : std::stod(f.l2_node));
  o.l2_edge = f.l2.value_or(f.l2_edge == "auto" ? 1e-3 : std::stod(f.l2_edge));
  o.num_threads = f.threads;
  if (f.class_weights == "inverse") {
    o.class_weights = pgm::inverse_frequency_class_weights(model, graphs);
  } else if (f.class_weights != "none") {
    throw std::invalid_argument("--class-weights: expected none or inverse, got '" + f.class_weights + "'");
  }
  return o;
}

/// Trainer options; progress lines go to stderr prefixed by `label`.
inline pgm::TrainerOptions trainer_options(const CrfTrainFlags& f, const std::string& label) {
  pgm::TrainerOptions o;
  o.algorithm = pgm::parse_optimizer(f.algorithm);
  o.ftol_rel = f.ftol_rel;
  o.max_evaluations = f.max_evaluations;
  o.max_seconds = f.max_seconds;
  if (!f.quiet) {
    // Throttled: the first evaluations, then about five lines per second.
    auto last = std::make_shared<double>(-1.0);
    o.callback = [label, last](const pgm::TrainingProgress& p) {
      if (p.evaluation <= 3 || p.seconds - *last >= 0.2) {
        *last = p.seconds;
        std::ostringstream line;
        line << label << "eval " << std::setw(4) << p.evaluation << "  iter " << std::setw(4) << p.iteration
             << "  objective " << std::setprecision(8) << p.objective << "  |grad| " << std::setprecision(3)
             << p.gradient_norm << "  " << std::fixed << std::setprecision(2) << p.seconds << " s\n";
        std::cerr << line.str() << std::flush;
      }
      return true;
    };
  }
  return o;
}

/// Whether the flags ask for inner cross-validated strengths.
inline bool selects(const CrfTrainFlags& f) { return !f.l2 && (f.l2_node == "auto" || f.l2_edge == "auto"); }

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
      << "; scored by " << r.solver
      << " accuracy, " << std::fixed << std::setprecision(2) << r.seconds << " s):\n"
      << std::defaultfloat;
  for (std::size_t k = 0; k < r.candidates.size(); ++k) {
    const pgm::SelectionCandidate& c = r.candidates[k];
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s  %s %-18s l2_node %-8s l2_edge %-9s accuracy %.4f (%d / %d)\n",
                  label.c_str(), static_cast<int>(k) == r.chosen ? "*" : " ",
                  c.variant.empty() ? "(local)" : c.variant.c_str(), strength_text(c.l2_node).c_str(),
                  strength_text(c.l2_edge).c_str(), c.accuracy(), c.correct, c.total);
    out << buf;
  }
}

/// Trains a model for `graphs` (the schema's type indices) as the flags say:
/// with the given strengths, or with strengths (and tie variant) chosen by
/// inner cross-validation inside `graphs`. `label` prefixes progress output.
inline pgm::SelectedModel fit_model(const pgm::CrfSchema& schema, const CrfTrainFlags& f,
                                    std::span<const pgm::LabelledCrfGraph> graphs, const std::string& label) {
  const pgm::CrfModel base = build_model(schema, f);
  const pgm::ObjectiveOptions po = objective_options(f, base, graphs);
  if (!selects(f)) {
    if (!f.select_ties.empty()) throw std::invalid_argument("--select-ties needs --l2-edge auto");
    pgm::SelectedModel out{base, {}, f.default_tie};
    out.training = pgm::train(out.model, graphs, po, trainer_options(f, label), !f.no_standardize);
    return out;
  }
  std::vector<pgm::ModelVariant> variants;
  if (f.select_ties.empty()) {
    variants.push_back({f.default_tie + (f.bias_tie.empty() ? "" : "/" + f.bias_tie), base});
  } else {
    for (const std::string& v : f.select_ties) {
      const auto slash = v.find('/');
      const std::string tie = v.substr(0, slash);
      const std::string bias = slash == std::string::npos ? std::string() : v.substr(slash + 1);
      variants.push_back({v, build_model(schema, f, tie, bias)});
    }
  }
  pgm::SelectionOptions so;
  so.folds = f.inner_folds;
  so.num_threads = f.threads;
  if (!f.grid_l2_node.empty()) so.grid.l2_node = f.grid_l2_node;
  if (!f.grid_l2_edge.empty()) so.grid.l2_edge = f.grid_l2_edge;
  // A strength given explicitly is a one-point grid.
  if (f.l2_node != "auto") so.grid.l2_node = {std::stod(f.l2_node)};
  if (f.l2_edge != "auto") {
    so.grid.l2_edge = {std::stod(f.l2_edge)};
    so.grid.allow_no_edges = false;
    if (!f.select_ties.empty()) throw std::invalid_argument("--select-ties needs --l2-edge auto");
  }
  if (f.unary_only) so.grid.l2_edge.clear(), so.grid.allow_no_edges = true;
  const auto solver = pgm::make_map_solver(pgm::parse_method(f.select_by));
  // The selection's inner fits report no progress; the final fit does.
  const pgm::TrainerOptions to = trainer_options(f, label);
  pgm::SelectedModel out = pgm::train_selected(variants, graphs, po, to, *solver, so, !f.no_standardize);
  return out;
}

inline void print_summary(std::ostream& out, const std::string& label, const pgm::TrainingSummary& s) {
  if (s.selection) print_selection(out, label, *s.selection);
  out << label << "training: " << s.objective << ", " << s.algorithm << ", " << s.termination << ", " << s.iterations << " iterations, "
      << s.evaluations << " evaluations, objective " << std::setprecision(8) << s.initial_objective << " -> "
      << s.final_objective << ", |grad| " << std::setprecision(3) << s.gradient_norm << ", " << std::fixed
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
