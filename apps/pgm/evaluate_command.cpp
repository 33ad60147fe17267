// pgm evaluate MODEL DATASET --method NAME: MAP accuracy of a trained CRF.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "crf_options.hpp"
#include "pgm/crf_model_io.hpp"

namespace pgm_app {

void add_evaluate_command(CLI::App& app) {
  struct Args {
    std::string model;
    std::string dataset;
    std::string method = "icm";
    std::vector<std::string> params;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("evaluate", "Score a trained CRF's MAP labels on a labelled dataset");
  cmd->add_option("MODEL", args->model, "Model file written by pgm train")->required();
  cmd->add_option("DATASET", args->dataset, "Labelled scene graphs (pgm-crf-dataset file)")->required();
  cmd->add_option("--method,-m", args->method, "MAP inference method")->capture_default_str();
  cmd->add_option("--param", args->params, "Method parameter KEY=VALUE; repeatable");
  cmd->callback([args]() {
    const pgm::CrfModelFile mf = pgm::read_crf_model(args->model);
    const pgm::CrfDataset ds = pgm::read_crf_dataset(args->dataset);
    std::size_t dropped = 0;
    const std::vector<pgm::LabelledCrfGraph> graphs = pgm::to_model_types(ds, mf.model, &dropped);
    if (dropped > 0)
      std::cerr << "note: " << dropped << " edges of types the model does not have are ignored\n";
    const auto solver = pgm::make_map_solver(pgm::parse_method(args->method), method_params(args->params));
    const auto pred = pgm::predict(mf.model, graphs, *solver);
    const auto reports = pgm::score_predictions(mf.model, graphs, pred);
    std::cout << "model " << args->model << ", dataset " << args->dataset << " (" << graphs.size()
              << " graphs), method " << args->method << '\n';
    for (int t = 0; t < mf.model.num_node_types(); ++t)
      if (reports[static_cast<std::size_t>(t)].total > 0)
        print_report(std::cout, mf.model.node_type(t).name, reports[static_cast<std::size_t>(t)]);
  });
}

}  // namespace pgm_app
