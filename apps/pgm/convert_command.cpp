// pgm convert IN OUT: between the UAI (.uai) and libDAI (.fg) model formats.
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "pgm/model_file.hpp"
#include "pgm/output_file.hpp"

namespace pgm_app {

void add_convert_command(CLI::App& app) {
  struct Args {
    std::string in;
    std::string out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "convert", "Convert a model between .uai and .fg (formats chosen by extension)");
  cmd->add_option("IN", args->in, "Model to read (.uai or .fg)")->required();
  cmd->add_option("OUT", args->out, "Model to write (.uai or .fg)")->required();
  cmd->callback([args]() {
    pgm::ensure_not_an_input(args->out, {args->in});
    const pgm::LabelledGraph m = pgm::read_model(args->in);
    pgm::model_format_of(args->out);  // reject an unknown extension before any work
    pgm::write_model(m.graph, m.labels, args->out);
    std::cerr << "pgm convert: " << args->in << " -> " << args->out << " ("
              << m.graph.num_variables() << " variables, " << m.graph.num_factors()
              << " factors)\n";
  });
}

}  // namespace pgm_app
