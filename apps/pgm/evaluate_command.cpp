// pgm evaluate MODEL DATASET --methods a,b: MAP accuracy, macro F1, energy and
// time of one or more inference methods on a labelled dataset.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "json_output.hpp"
#include "method_table.hpp"
#include "pgm/crf_model_io.hpp"
#include "pgm/output_file.hpp"

namespace pgm_app {

void add_evaluate_command(CLI::App& app) {
  struct Args {
    std::string model;
    std::string dataset;
    MethodFlags m;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("evaluate", "Score a trained CRF's MAP labels on a labelled dataset");
  cmd->add_option("MODEL", args->model, "Model file written by pgm train")->required();
  cmd->add_option("DATASET", args->dataset, "Labelled scene graphs (pgm-crf-dataset file)")->required();
  add_method_flags(*cmd, args->m, "Also write the scores as JSON to this file ('-': stdout, instead of the table)");
  cmd->callback([args]() {
    if (!args->m.json.empty()) pgm::ensure_not_an_input(args->m.json, {args->model, args->dataset});
    const std::vector<pgm::Method> method_list = parse_method_list(args->m.list());
    const std::vector<pgm::NamedMapSolver> solvers = make_map_solvers(method_list, args->m.params);
    const pgm::CrfModelFile mf = pgm::read_crf_model(args->model);
    const pgm::CrfDataset ds = pgm::read_crf_dataset(args->dataset);
    std::size_t dropped = 0;
    const std::vector<pgm::LabelledCrfGraph> graphs = pgm::to_model_types(ds, mf.model, &dropped);
    if (dropped > 0) std::cerr << "note: " << dropped << " edges of types the model does not have are ignored\n";
    if (const std::size_t unlabelled = pgm::count_unlabelled(graphs); unlabelled > 0)
      std::cerr << "note: " << unlabelled << " nodes without a class ('?') are predicted but not scored\n";
    const std::vector<pgm::MethodScores> scores = pgm::evaluate_methods(mf.model, graphs, solvers);
    if (args->m.json != "-") {
      std::string names;
      for (const auto& s : scores) names += (names.empty() ? "" : ", ") + s.method;
      std::cout << "model " << args->model << ", dataset " << args->dataset << " (" << graphs.size() << " graphs), "
                << (scores.size() == 1 ? "method " : "methods ") << names << '\n';
      print_method_table(std::cout, scores);
      std::cout << '\n';
      print_method_reports(std::cout, scores);
    }
    if (!args->m.json.empty()) {
      nlohmann::ordered_json doc = json_output::document("pgm-evaluate", 1);
      doc["model"] = args->model;
      doc["dataset"] = args->dataset;
      doc["graphs"] = graphs.size();
      doc["methods"] = method_scores_json(scores);
      write_json(args->m.json, doc);
    }
  });
}

}  // namespace pgm_app
