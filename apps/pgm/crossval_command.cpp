// pgm crossval DATASET: leave-one-group-out cross-validation of CRF training
// and MAP inference (the paper's leave-one-scene-out, Section 5.2), over one
// or several inference methods. The L2 selection of each fold runs inside
// that fold's training graphs only.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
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
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("crossval", "Leave-one-group-out cross-validation of CRF training and inference");
  cmd->add_option("DATASET", args->dataset, "Labelled scene graphs (pgm-crf-dataset file)")->required();
  add_method_flags(*cmd, args->m,
                   "Also write the folds, the chosen strengths and the scores as JSON to this file ('-': stdout)");
  add_crf_train_flags(*cmd, args->flags);
  cmd->callback([args, cmd]() {
    if (!args->m.json.empty()) pgm::ensure_not_an_input(args->m.json, {args->dataset});
    const std::vector<pgm::Method> method_list = parse_method_list(args->m.list());
    const std::vector<pgm::NamedMapSolver> solvers = make_map_solvers(method_list, args->m.params);
    // The selection scores candidates with the first method the folds are
    // scored by, unless told otherwise.
    if (cmd->count("--select-by") == 0) args->flags.select_by = pgm::to_string(method_list.front());
    const bool to_stdout = args->m.json == "-";
    std::ostream& text = to_stdout ? std::cerr : std::cout;

    const pgm::CrfDataset ds = pgm::read_crf_dataset(args->dataset);
    const pgm::CrfModel prototype = build_model(ds.schema, args->flags);
    const std::vector<pgm::LabelledCrfGraph> graphs = pgm::to_model_types(ds, prototype);
    pgm::require_labelled(graphs, args->dataset);
    const auto folds = pgm::leave_one_group_out(graphs);
    if (folds.size() < 2)
      throw std::invalid_argument(args->dataset + ": cross-validation needs at least two groups, found " +
                                  std::to_string(folds.size()));
    std::string names;
    for (const auto& s : solvers) names += (names.empty() ? "" : ", ") + s.name;
    text << "dataset " << args->dataset << ": " << graphs.size() << " graphs, " << folds.size() << " groups; "
         << prototype.num_parameters() << " weights; " << (solvers.size() == 1 ? "method " : "methods ") << names
         << '\n';
    char line[512];
    std::snprintf(line, sizeof line, "%-28s %7s %7s %7s %9s %9s %10s %10s\n", "fold (test group)", "train", "test",
                  "nodes", "accuracy", "train_s", "l2_node", "l2_edge");
    text << line;

    std::vector<pgm::MethodScores> total(solvers.size());
    nlohmann::ordered_json fold_docs = nlohmann::ordered_json::array();
    double train_seconds = 0.0;
    int fold_no = 0;
    for (const pgm::Fold& fold : folds) {
      ++fold_no;
      std::vector<pgm::LabelledCrfGraph> train;
      std::vector<pgm::LabelledCrfGraph> test;
      for (int g : fold.train) train.push_back(graphs[static_cast<std::size_t>(g)]);
      for (int g : fold.test) test.push_back(graphs[static_cast<std::size_t>(g)]);
      const std::string label = "[fold " + std::to_string(fold_no) + "/" + std::to_string(folds.size()) + "] ";
      const auto t0 = std::chrono::steady_clock::now();
      // The selection of this fold sees only its training graphs.
      const pgm::SelectedModel fitted = fit_model(ds.schema, args->flags, train, label);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      train_seconds += seconds;
      if (!args->flags.quiet) print_summary(std::cerr, label, fitted.training);
      std::vector<pgm::MethodScores> scores = pgm::evaluate_methods(fitted.model, test, solvers);
      for (std::size_t m = 0; m < scores.size(); ++m) total[m].merge(scores[m]);
      std::snprintf(line, sizeof line, "%-28s %7zu %7zu %7d %9.4f %9.3f %10s %10s\n", fold.test_group.c_str(),
                    train.size(), test.size(), scores.front().total, scores.front().accuracy, seconds,
                    strength_text(fitted.training.l2_node).c_str(), strength_text(fitted.training.l2_edge).c_str());
      text << line << std::flush;
      if (!args->m.json.empty()) {
        nlohmann::ordered_json fj;
        fj["test_group"] = fold.test_group;
        fj["train_graphs"] = train.size();
        fj["test_graphs"] = test.size();
        fj["train_seconds"] = seconds;
        fj["l2_node"] = strength_json(fitted.training.l2_node);
        fj["l2_edge"] = strength_json(fitted.training.l2_edge);
        fj["variant"] = fitted.variant;
        if (fitted.training.selection) fj["selection"] = selection_json(*fitted.training.selection);
        fj["methods"] = method_scores_json(scores);
        fold_docs.push_back(fj);
      }
    }
    for (pgm::MethodScores& s : total) s.finish();
    std::snprintf(line, sizeof line, "mean training time per fold: %.3f s\n", train_seconds / folds.size());
    text << line << "total over all folds\n";
    print_method_table(text, total);
    text << '\n';
    print_method_reports(text, total);
    if (!args->m.json.empty()) {
      nlohmann::ordered_json doc;
      doc["dataset"] = args->dataset;
      doc["graphs"] = graphs.size();
      doc["groups"] = folds.size();
      doc["objective"] = args->flags.objective;
      doc["l2_node"] = args->flags.l2 ? nlohmann::ordered_json(*args->flags.l2) : nlohmann::ordered_json(args->flags.l2_node);
      doc["l2_edge"] = args->flags.l2 ? nlohmann::ordered_json(*args->flags.l2) : nlohmann::ordered_json(args->flags.l2_edge);
      doc["methods"] = method_scores_json(total);
      doc["folds"] = fold_docs;
      write_json(args->m.json, doc);
    }
  });
}

}  // namespace pgm_app
