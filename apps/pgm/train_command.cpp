// pgm train DATASET --out MODEL: pseudo-likelihood training of a CRF.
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
  CLI::App* cmd = app.add_subcommand("train", "Train a CRF on a labelled dataset (pseudo-likelihood, NLopt)");
  cmd->add_option("DATASET", args->dataset, "Labelled scene graphs (pgm-crf-dataset file)")->required();
  cmd->add_option("--out,-o", args->out, "Model file to write (JSON)")->required();
  add_crf_train_flags(*cmd, args->flags);
  cmd->callback([args]() {
    pgm::ensure_not_an_input(args->out, {args->dataset});
    const pgm::CrfDataset ds = pgm::read_crf_dataset(args->dataset);
    pgm::CrfModel model = build_model(ds.schema, args->flags);
    std::vector<pgm::LabelledCrfGraph> graphs = pgm::to_model_types(ds, model);
    if (graphs.empty()) throw std::invalid_argument(args->dataset + ": the dataset has no graphs");
    if (!args->flags.quiet)
      std::cerr << "training " << model.num_parameters() << " weights (" << model.num_node_parameters() << " node, "
                << model.num_edge_parameters() << " edge) on " << graphs.size() << " graphs\n";
    const pgm::PseudoLikelihoodOptions po = objective_options(args->flags, model, graphs);
    const pgm::TrainerOptions to = trainer_options(args->flags, "");
    const pgm::TrainingSummary s = pgm::train(model, graphs, po, to, !args->flags.no_standardize);
    pgm::write_crf_model(args->out, model, s);
    print_summary(std::cout, "", s);
    std::cout << "model written to " << args->out << '\n';
  });
}

}  // namespace pgm_app
