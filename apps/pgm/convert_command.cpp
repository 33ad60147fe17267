// pgm convert IN OUT: between the UAI (.uai) and libDAI (.fg) model formats;
// pgm convert --model MODEL --dataset DATASET --graph N OUT: one scene graph
// of a CRF dataset, instantiated under a trained model, as a .uai or .fg model.
#include <iostream>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_main.hpp"
#include "commands.hpp"
#include "pgm/crf_dataset.hpp"
#include "pgm/crf_graph.hpp"
#include "pgm/crf_model_io.hpp"
#include "pgm/model_file.hpp"
#include "pgm/output_file.hpp"

namespace pgm_app {

void add_convert_command(CLI::App& app) {
  struct Args {
    std::vector<std::string> files;
    std::string out;
    std::string model;
    std::string dataset;
    int graph = -1;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "convert",
      "Convert a model between .uai and .fg, or write one CRF scene graph as a model (formats chosen by extension)");
  cmd->add_option("FILES", args->files, "IN OUT (model to read, model to write), or OUT with --model")->expected(0, 2);
  cmd->add_option("--out,-o,--output", args->out, "Model to write (instead of the last positional argument)");
  cmd->add_flag("--quiet,-q", args->quiet, "No summary on stderr");
  CLI::Option* model = cmd->add_option("--model", args->model, "CRF model file written by pgm train");
  CLI::Option* dataset = cmd->add_option("--dataset", args->dataset, "Scene graphs (pgm-crf-dataset file)");
  CLI::Option* graph = cmd->add_option("--graph", args->graph, "Index of the scene graph in DATASET (from 0)");
  model->needs(dataset)->needs(graph);
  dataset->needs(model);
  graph->needs(model);
  cmd->callback([args]() {
    const bool from_crf = !args->model.empty();
    std::vector<std::string> files = args->files;
    if (args->out.empty()) {
      if (files.empty()) throw cli_main::UsageError("convert: no output model given (OUT or --out)");
      args->out = files.back();
      files.pop_back();
    }
    const std::size_t inputs = from_crf ? 0 : 1;
    if (files.size() != inputs)
      throw cli_main::UsageError(from_crf ? "convert: with --model, give only the output model (OUT or --out)"
                                          : "convert: expected IN OUT (or IN --out OUT)");

    if (!from_crf) {
      const std::string& in = files.front();
      pgm::ensure_not_an_input(args->out, {in});
      pgm::model_format_of(args->out);  // reject an unknown extension before any work
      const pgm::LabelledGraph m = pgm::read_model(in);
      pgm::write_model(m.graph, m.labels, args->out);
      if (!args->quiet)
        std::cerr << "pgm convert: " << in << " -> " << args->out << " (" << m.graph.num_variables() << " variables, "
                  << m.graph.num_factors() << " factors)\n";
      return;
    }

    pgm::ensure_not_an_input(args->out, {args->model, args->dataset});
    pgm::model_format_of(args->out);
    const pgm::CrfModelFile mf = pgm::read_crf_model(args->model);
    pgm::CrfDataset ds = pgm::read_crf_dataset(args->dataset);
    const std::size_t n = ds.graphs.size();
    if (args->graph < 0 || static_cast<std::size_t>(args->graph) >= n)
      throw std::invalid_argument("--graph " + std::to_string(args->graph) + ": " + args->dataset + " has " +
                                  std::to_string(n) + (n == 1 ? " graph" : " graphs") +
                                  (n == 0 ? "" : " (0 to " + std::to_string(n - 1) + ")"));
    ds.graphs = {ds.graphs[static_cast<std::size_t>(args->graph)]};
    std::size_t dropped = 0;
    const pgm::LabelledCrfGraph g = pgm::to_model_types(ds, mf.model, &dropped).front();
    if (dropped > 0) std::cerr << "note: " << dropped << " edges of types the model does not have are ignored\n";
    const pgm::FactorGraph fg = pgm::instantiate(mf.model, g.graph);
    std::vector<std::int64_t> labels(static_cast<std::size_t>(fg.num_variables()));
    std::iota(labels.begin(), labels.end(), std::int64_t{0});
    pgm::write_model(fg, labels, args->out);
    if (!args->quiet)
      std::cerr << "pgm convert: graph " << args->graph << " (group " << g.group << ") of " << args->dataset
                << " under " << args->model << " -> " << args->out << " (" << fg.num_variables() << " variables, "
                << fg.num_factors() << " factors)\n";
  });
}

}  // namespace pgm_app
