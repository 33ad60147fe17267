// pgm: inference, format conversion, CRF training and prediction from the command line.
#include <exception>
#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pgm: discrete graphical models — inference, conversion, CRF training"};
  app.require_subcommand(1);
  pgm_app::add_infer_command(app);
  pgm_app::add_compare_command(app);
  pgm_app::add_convert_command(app);
  pgm_app::add_train_command(app);
  pgm_app::add_evaluate_command(app);
  pgm_app::add_predict_command(app);
  pgm_app::add_crossval_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "pgm: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
