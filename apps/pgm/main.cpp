// pgm: inference, format conversion, CRF training and prediction from the command line.
#include "cli_main.hpp"
#include "commands.hpp"
#include "pgm/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pgm: discrete graphical models — inference, conversion, CRF training"};
  app.require_subcommand(1);
  cli_main::add_version_flag(app, "pgm", PGM_VERSION_STRING);
  pgm_app::add_infer_command(app);
  pgm_app::add_compare_command(app);
  pgm_app::add_convert_command(app);
  pgm_app::add_train_command(app);
  pgm_app::add_evaluate_command(app);
  pgm_app::add_predict_command(app);
  pgm_app::add_crossval_command(app);
  pgm_app::add_methods_command(app);
  return cli_main::run(app, argc, argv, "pgm");
}
