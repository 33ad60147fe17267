#pragma once
// The flags of the L2 selection's pick that `pgm train` / `crossval` and
// `anchoring train` / `evaluate` share: --select-rule, --select-default,
// --select-score and --select-marginals (docs/pgm/training.md,
// "Hyperparameter selection").

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_main.hpp"
#include "flag_checks.hpp"
#include "pgm/methods.hpp"
#include "pgm/selection_result.hpp"

namespace selection_flags {

/// Where the flags store their values.
struct Targets {
  std::string& rule;
  pgm::DefaultStrengths& defaults;
  std::string& score;
  std::string& marginals;
};

/// Adds the four flags to `cmd`; `labels` names what the MAP labels of the
/// accuracy come from, `marginals_default` says what an empty
/// --select-marginals means (empty: the value shown is the default).
inline void add(CLI::App& cmd, Targets t, const std::string& labels, const std::string& marginals_default = {}) {
  cmd.add_option("--select-rule", t.rule,
                 "How the selection picks: best (highest inner score), one-se (the strongest regularisation within "
                 "one standard error of the best), paired-se (the same, with the fold-by-fold deficit against the "
                 "best and its standard error) or prefer-default (the --select-default strengths unless the best "
                 "beats them by more than its standard error)")
      ->capture_default_str()
      ->check(cli_main::accepted_by(pgm::parse_selection_rule, "RULE"));
  pgm::DefaultStrengths& defaults = t.defaults;
  cmd.add_option_function<std::vector<double>>(
         "--select-default",
         [&defaults](const std::vector<double>& v) {
           if (v.size() != 2) throw CLI::ValidationError("--select-default", "expected two strengths, NODE,EDGE");
           defaults = {v[0], v[1]};
         },
         "The strengths --select-rule prefer-default keeps unless the inner folds clearly prefer others, NODE,EDGE "
         "(default " +
             flag_checks::number_text(defaults.l2_node) + "," + flag_checks::number_text(defaults.l2_edge) + ")")
      ->delimiter(',')
      ->check(flag_checks::finite_non_negative());
  cmd.add_option("--select-score", t.score,
                 "What the selection scores the candidates by: accuracy (of the " + labels +
                     " labels) or log-loss (minus the log of the true label's marginal, from --select-marginals)")
      ->capture_default_str()
      ->check(cli_main::accepted_by(pgm::parse_selection_score, "SCORE"));
  auto* m = cmd.add_option("--select-marginals", t.marginals,
                           "Marginal method of --select-score log-loss" +
                               (marginals_default.empty() ? std::string() : " (default: " + marginals_default + ")"))
                ->check(cli_main::accepted_by(pgm::parse_method, "METHOD"));
  if (marginals_default.empty()) m->capture_default_str();
}

}  // namespace selection_flags
