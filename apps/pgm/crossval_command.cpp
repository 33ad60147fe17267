// pgm crossval DATASET: leave-one-group-out cross-validation of CRF training
// and MAP inference (the paper's leave-one-scene-out, Section 5.2).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "crf_options.hpp"

namespace pgm_app {

void add_crossval_command(CLI::App& app) {
  struct Args {
    std::string dataset;
    std::string method = "icm";
    std::vector<std::string> params;
    CrfTrainFlags flags;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("crossval", "Leave-one-group-out cross-validation of CRF training and inference");
  cmd->add_option("DATASET", args->dataset, "Labelled scene graphs (pgm-crf-dataset file)")->required();
  cmd->add_option("--method,-m", args->method, "MAP inference method")->capture_default_str();
  cmd->add_option("--param", args->params, "Method parameter KEY=VALUE; repeatable");
  add_crf_train_flags(*cmd, args->flags);
  cmd->callback([args, cmd]() {
    // The selection scores candidates with the method the folds are scored by,
    // unless told otherwise.
    if (cmd->count("--select-by") == 0) args->flags.select_by = args->method;
    const pgm::CrfDataset ds = pgm::read_crf_dataset(args->dataset);
    const pgm::CrfModel prototype = build_model(ds.schema, args->flags);
    const std::vector<pgm::LabelledCrfGraph> graphs = pgm::to_model_types(ds, prototype);
    const auto folds = pgm::leave_one_group_out(graphs);
    if (folds.size() < 2)
      throw std::invalid_argument(args->dataset + ": cross-validation needs at least two groups, found " +
                                  std::to_string(folds.size()));
    const auto solver = pgm::make_map_solver(pgm::parse_method(args->method), method_params(args->params));
    std::cout << "dataset " << args->dataset << ": " << graphs.size() << " graphs, " << folds.size()
              << " groups; " << prototype.num_parameters() << " weights; method " << args->method << '\n';
    int fold_no = 0;
    // The selection of each fold sees only that fold's training graphs.
    const auto train_fn = [&](std::span<const pgm::LabelledCrfGraph> train) {
      ++fold_no;
      const std::string label = "[fold " + std::to_string(fold_no) + "/" + std::to_string(folds.size()) + "] ";
      pgm::SelectedModel fitted = fit_model(ds.schema, args->flags, train, label);
      if (!args->flags.quiet) print_summary(std::cerr, label, fitted.training);
      return std::move(fitted.model);
    };
    const auto predict_fn = [&](const pgm::CrfModel& model, std::span<const pgm::LabelledCrfGraph> test) {
      return pgm::predict(model, test, *solver);
    };
    std::printf("%-28s %7s %7s %7s %9s %9s %9s\n", "fold (test group)", "train", "test", "nodes", "accuracy",
                "train_s", "infer_s");
    const auto on_fold = [&](const pgm::FoldResult& fr) {
      int nodes = 0;
      int correct = 0;
      for (const auto& r : fr.reports) {
        nodes += r.total;
        correct += r.correct;
      }
      std::printf("%-28s %7zu %7zu %7d %9.4f %9.3f %9.3f\n", fr.fold.test_group.c_str(), fr.fold.train.size(),
                  fr.fold.test.size(), nodes, nodes > 0 ? static_cast<double>(correct) / nodes : 0.0,
                  fr.train_seconds, fr.predict_seconds);
      std::fflush(stdout);
    };
    const pgm::CrossValidationResult result = pgm::cross_validate(graphs, folds, train_fn, predict_fn, on_fold);
    double train_s = 0.0;
    for (const auto& fr : result.folds) train_s += fr.train_seconds;
    std::printf("mean training time per fold: %.3f s\n", result.folds.empty() ? 0.0 : train_s / result.folds.size());
    std::cout << "total over all folds\n";
    for (int t = 0; t < prototype.num_node_types(); ++t)
      if (result.total[static_cast<std::size_t>(t)].total > 0)
        print_report(std::cout, prototype.node_type(t).name, result.total[static_cast<std::size_t>(t)]);
  });
}

}  // namespace pgm_app
