// pgm crossval DATASET: leave-one-group-out cross-validation of CRF training
// and MAP inference (the paper's leave-one-scene-out, Section 5.2), over one
// or several inference methods. The L2 selection of each fold runs inside
// that fold's training graphs only.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "json_output.hpp"
#include "crf_options.hpp"
#include "method_table.hpp"
#include "pgm/output_file.hpp"

namespace pgm_app {

namespace {

nlohmann::ordered_json strength_json(double v) {
  if (v == pgm::kNoEdges) return "no edges";
  return v;
}

nlohmann::ordered_json selection_json(const pgm::SelectionResult& r) {
  nlohmann::ordered_json j;
  j["scheme"] = r.scheme;
  j["folds"] = r.folds;
  j["solver"] = r.solver;
  j["rule"] = pgm::to_string(r.rule);
  if (r.rule == pgm::SelectionRule::kPreferDefault)
    j["default_strengths"] = {{"l2_node", r.default_strengths.l2_node}, {"l2_edge", r.default_strengths.l2_edge}};
  j["score"] = pgm::to_string(r.score);
  if (r.score == pgm::SelectionScore::kLogLoss) j["marginal_solver"] = r.marginal_solver;
  if (!r.note.empty()) j["note"] = r.note;
  j["seconds"] = r.seconds;
  nlohmann::ordered_json cands = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < r.candidates.size(); ++k) {
    const pgm::SelectionCandidate& c = r.candidates[k];
    nlohmann::ordered_json cj;
    cj["variant"] = c.variant;
    cj["l2_node"] = strength_json(c.l2_node);
    cj["l2_edge"] = strength_json(c.l2_edge);
    cj["accuracy"] = c.accuracy();
    cj["correct"] = c.correct;
    cj["total"] = c.total;
    if (r.score == pgm::SelectionScore::kLogLoss) cj["log_loss"] = c.log_loss();
    cj["standard_error"] = c.standard_error(r.score);
    cj["fold_correct"] = c.fold_correct;
    cj["fold_total"] = c.fold_total;
    cj["chosen"] = static_cast<int>(k) == r.chosen;
    cands.push_back(cj);
  }
  j["candidates"] = cands;
  return j;
}

}  // namespace

void add_crossval_command(CLI::App& app) {
  struct Args {
    std::string dataset;
    MethodFlags m;
    CrfTrainFlags flags;
    int folds = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("crossval", "Leave-one-group-out cross-validation of CRF training and inference");
  cmd->add_option("DATASET", args->dataset, "Labelled scene graphs (pgm-crf-dataset file)")->required();
  add_method_flags(*cmd, args->m,
                   "Also write the folds, the chosen strengths and the scores as JSON to this file ('-': stdout)");
  add_crf_train_flags(*cmd, args->flags);
  cmd->add_option("--folds", args->folds, "Outer folds: 0 leaves one group out; K >= 2 deals the groups into K folds")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  cmd->callback([args]() {
    if (!args->m.json.empty()) pgm::ensure_not_an_input(args->m.json, {args->dataset});
    const std::vector<pgm::Method> method_list = parse_method_list(args->m.list());
    const std::vector<pgm::NamedMapSolver> solvers = make_map_solvers(method_list, args->m.params);
    const bool to_stdout = args->m.json == "-";
    std::ostream& text = to_stdout ? std::cerr : std::cout;
    const pgm::CrfDataset ds = pgm::read_crf_dataset(args->dataset);

    char line[512];
    std::size_t fold_count = 0;
    const auto label = [&fold_count](int number) {
      return "[fold " + std::to_string(number) + "/" + std::to_string(fold_count) + "] ";
    };
    nlohmann::ordered_json fold_docs = nlohmann::ordered_json::array();
    pgm::CrfCrossvalHooks hooks;
    hooks.on_start = [&](const pgm::CrfCrossvalPlan& plan) {
      fold_count = plan.folds;
      std::string names;
      for (const auto& s : solvers) names += (names.empty() ? "" : ", ") + s.name;
      text << "dataset " << args->dataset << ": " << plan.graphs << " graphs, " << plan.folds
           << (args->folds == 0 ? " groups; " : " folds (" + plan.scheme + "); ") << plan.weights << " weights; "
           << (solvers.size() == 1 ? "method " : "methods ") << names << '\n';
      std::snprintf(line, sizeof line, "%-28s %7s %7s %7s %9s %9s %10s %10s\n", "fold (test group)", "train", "test",
                    "nodes", "accuracy", "train_s", "l2_node", "l2_edge");
      text << line;
    };
    hooks.progress = [&](int number, std::size_t) { return progress_printer(args->flags, label(number)); };
    hooks.on_fold = [&](const pgm::CrfFoldOutcome& f) {
      if (!args->flags.quiet) print_summary(std::cerr, label(f.number), f.training);
      std::snprintf(line, sizeof line, "%-28s %7zu %7zu %7d %9.4f %9.3f %10s %10s\n", f.fold.test_group.c_str(),
                    f.fold.train.size(), f.fold.test.size(), f.scores.front().total, f.scores.front().accuracy,
                    f.train_seconds, strength_text(f.training.l2_node).c_str(),
                    strength_text(f.training.l2_edge).c_str());
      text << line << std::flush;
      if (!args->m.json.empty()) {
        nlohmann::ordered_json fj;
        fj["test_group"] = f.fold.test_group;
        fj["train_graphs"] = f.fold.train.size();
        fj["test_graphs"] = f.fold.test.size();
        fj["train_seconds"] = f.train_seconds;
        fj["l2_node"] = strength_json(f.training.l2_node);
        fj["l2_edge"] = strength_json(f.training.l2_edge);
        fj["variant"] = f.variant;
        if (f.training.selection) fj["selection"] = selection_json(*f.training.selection);
        fj["methods"] = method_scores_json(f.scores);
        fold_docs.push_back(fj);
      }
    };
    const pgm::CrfCrossvalResult r =
        pgm::crossval_crf(ds, args->flags.options, solvers, args->dataset, args->folds, hooks);

    std::snprintf(line, sizeof line, "mean training time per fold: %.3f s\n", r.mean_train_seconds);
    text << line << "total over all folds\n";
    print_method_table(text, r.total);
    text << '\n';
    print_method_reports(text, r.total);
    if (!args->m.json.empty()) {
      const pgm::CrfTrainOptions& o = args->flags.options;
      nlohmann::ordered_json doc = json_output::document("pgm-crossval", 1);
      doc["dataset"] = args->dataset;
      doc["graphs"] = r.plan.graphs;
      doc["groups"] = r.plan.folds;
      if (args->folds != 0) doc["scheme"] = r.plan.scheme;
      doc["objective"] = o.objective;
      doc["l2_node"] = o.l2 ? nlohmann::ordered_json(*o.l2) : nlohmann::ordered_json(o.l2_node);
      doc["l2_edge"] = o.l2 ? nlohmann::ordered_json(*o.l2) : nlohmann::ordered_json(o.l2_edge);
      doc["methods"] = method_scores_json(r.total);
      doc["folds"] = fold_docs;
      write_json(args->m.json, doc);
    }
  });
}

}  // namespace pgm_app
