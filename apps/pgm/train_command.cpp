// pgm train DATASET --out MODEL: training of a CRF, its L2 strengths chosen by
// inner cross-validation unless given.
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "crf_options.hpp"
#include "pgm/crf_model_io.hpp"
#include "pgm/output_file.hpp"

namespace pgm_app {

void add_train_command(CLI::App& app) {
  struct Args {
    std::string dataset;
    std::string out;
    CrfTrainFlags flags;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("train", "Train a CRF on a labelled dataset (L2 strengths by inner cross-validation unless given)");
  cmd->add_option("DATASET", args->dataset, "Labelled scene graphs (pgm-crf-dataset file)")->required();
  cmd->add_option("--out,-o", args->out, "Model file to write (JSON)")->required();
  add_crf_train_flags(*cmd, args->flags);
  cmd->callback([args]() {
    pgm::ensure_not_an_input(args->out, {args->dataset});
    const pgm::CrfDataset ds = pgm::read_crf_dataset(args->dataset);
    const pgm::CrfModel prototype = build_model(ds.schema, args->flags);
    std::vector<pgm::LabelledCrfGraph> graphs = pgm::to_model_types(ds, prototype);
    if (graphs.empty()) throw std::invalid_argument(args->dataset + ": the dataset has no graphs");
    if (!args->flags.quiet)
      std::cerr << "training " << prototype.num_parameters() << " weights (" << prototype.num_node_parameters()
                << " node, " << prototype.num_edge_parameters() << " edge) on " << graphs.size() << " graphs"
                << (selects(args->flags) ? ", L2 strengths chosen by inner cross-validation" : "") << '\n';
    const pgm::SelectedModel fitted = fit_model(ds.schema, args->flags, graphs, "");
    pgm::write_crf_model(args->out, fitted.model, fitted.training);
    print_summary(std::cout, "", fitted.training);
    std::cout << "model written to " << args->out << '\n';
  });
}

}  // namespace pgm_app
