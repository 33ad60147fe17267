#pragma once
// Flags shared by `pgm train` and `pgm crossval`: how a model is built from a
// dataset's schema (unary mode, biases, ties) and how it is trained, plus the
// report printing shared with `pgm evaluate`.

#include <algorithm>
#include <chrono>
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
#include "pgm/pseudo_likelihood.hpp"

namespace pgm_app {

struct CrfTrainFlags {
  std::string unary_mode = "confidence_scaled";
  bool node_bias = false;
  bool edge_bias = false;
  std::string default_tie = "full";
  std::vector<std::string> ties;  // NAME=KIND or NAME=transpose:SOURCE
  bool no_standardize = false;
  bool unary_only = false;
  std::optional<double> l2;  // both strengths at once; empty = --l2-node and --l2-edge apply
  double l2_node = 1e-3;
  double l2_edge = 1e-3;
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
  cmd.add_flag("--node-bias", f.node_bias, "Add a bias feature to every node type (a learnt class prior)");
  cmd.add_flag("--edge-bias", f.edge_bias, "Add a bias feature to every edge type (class co-occurrence)");
  cmd.add_option("--ties", f.default_tie, "Weight tie of every edge feature: full, symmetric or diagonal")
      ->capture_default_str();
  cmd.add_option("--tie", f.ties,
                 "Tie of one edge feature, NAME=KIND (full, symmetric, diagonal) or NAME=transpose:OTHER; repeatable");
  cmd.add_flag("--no-standardize", f.no_standardize, "Use raw features (no standardisation learnt from the data)");
  cmd.add_flag("--unary-only", f.unary_only, "Drop all edges: local features only");
  cmd.add_option_function<double>(
         "--l2", [&f](const double& v) { f.l2 = v; },
         "L2 strength for node and edge weights (overrides --l2-node and --l2-edge)")
      ->check(flag_checks::finite_non_negative());
  cmd.add_option("--l2-node", f.l2_node, "L2 strength for node weights")
      ->capture_default_str()
      ->check(flag_checks::finite_non_negative());
  cmd.add_option("--l2-edge", f.l2_edge, "L2 strength for edge weights")
      ->capture_default_str()
      ->check(flag_checks::finite_non_negative());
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

/// The model a dataset's schema gets under the flags (zero weights).
inline pgm::CrfModel build_model(const pgm::CrfSchema& schema, const CrfTrainFlags& f) {
  const pgm::UnaryMode mode = pgm::parse_unary_mode(f.unary_mode);
  std::vector<pgm::NodeType> nts = schema.node_types;
  for (pgm::NodeType& nt : nts) {
    nt.bias = f.node_bias;
    nt.unary_mode = mode;
  }
  std::vector<pgm::EdgeType> ets;
  if (!f.unary_only) ets = schema.edge_types;
  const pgm::TieKind def = pgm::parse_tie_kind(f.default_tie);
  if (def == pgm::TieKind::kTranspose) throw std::invalid_argument("--ties: transpose needs a source feature; use --tie");
  std::vector<bool> used(f.ties.size(), false);
  for (pgm::EdgeType& et : ets) {
    et.bias = f.edge_bias;
    const int nf = et.num_effective_features();
    et.ties.assign(static_cast<std::size_t>(nf), pgm::WeightTie{def, -1});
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

inline pgm::PseudoLikelihoodOptions objective_options(const CrfTrainFlags& f, const pgm::CrfModel& model,
                                                      std::span<const pgm::LabelledCrfGraph> graphs) {
  pgm::PseudoLikelihoodOptions o;
  o.l2_node = f.l2.value_or(f.l2_node);
  o.l2_edge = f.l2.value_or(f.l2_edge);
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

inline void print_summary(std::ostream& out, const std::string& label, const pgm::TrainingSummary& s) {
  out << label << "training: " << s.algorithm << ", " << s.termination << ", " << s.iterations << " iterations, "
      << s.evaluations << " evaluations, objective " << std::setprecision(8) << s.initial_objective << " -> "
      << s.final_objective << ", |grad| " << std::setprecision(3) << s.gradient_norm << ", " << std::fixed
      << std::setprecision(2) << s.seconds << " s, " << s.num_parameters << " weights, " << s.num_graphs
      << " graphs\n"
      << std::defaultfloat;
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

/// `--param key=value` strings to method parameters.
inline pgm::MethodParams method_params(const std::vector<std::string>& specs) {
  pgm::MethodParams p;
  for (const std::string& s : specs) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--param '" + s + "': expected KEY=VALUE");
    p[s.substr(0, eq)] = s.substr(eq + 1);
  }
  return p;
}

}  // namespace pgm_app
