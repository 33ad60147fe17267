// pgm train DATASET --out MODEL: training of a CRF, its L2 strengths chosen by
// inner cross-validation unless given.
#include <iostream>
#include <memory>
#include <stdexcept>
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
  CLI::App* cmd = app.add_subcommand(
      "train", "Train a CRF on a labelled dataset (L2 strengths by inner cross-validation unless given)");
  cmd->add_option("DATASET", args->dataset, "Labelled scene graphs (pgm-crf-dataset file)")->required();
  cmd->add_option("--out,-o", args->out, "Model file to write (JSON)")->required();
  add_crf_train_flags(*cmd, args->flags);
  cmd->callback([args]() {
    pgm::ensure_not_an_input(args->out, {args->dataset});
    const pgm::CrfDataset ds = pgm::read_crf_dataset(args->dataset);
    const pgm::CrfTrainOptions& options = args->flags.options;
    const pgm::CrfTrainingSet set = pgm::crf_training_set(ds, options);
    if (set.graphs.empty()) throw std::invalid_argument(args->dataset + ": the dataset has no graphs");
    if (!args->flags.quiet)
      std::cerr << "training " << set.prototype.num_parameters() << " weights (" << set.prototype.num_node_parameters()
                << " node, " << set.prototype.num_edge_parameters() << " edge) on " << set.graphs.size() << " graphs"
                << (pgm::selects_strengths(options) ? ", L2 strengths chosen by inner cross-validation" : "") << '\n';
    const pgm::SelectedModel fitted = pgm::fit_crf(ds.schema, options, set.graphs, progress_printer(args->flags, ""));
    pgm::write_crf_model(args->out, fitted.model, fitted.training);
    print_summary(std::cout, "", fitted.training);
    std::cout << "model written to " << args->out << '\n';
  });
}

}  // namespace pgm_app
