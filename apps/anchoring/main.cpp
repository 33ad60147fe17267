// anchoring: the context-aware anchoring system from the command line.
#include <exception>
#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"anchoring: context-aware 3D object anchoring for mobile robots"};
  app.require_subcommand(1);
  anchoring_app::add_simulate_command(app);
  anchoring_app::add_inspect_command(app);
  anchoring_app::add_train_command(app);
  anchoring_app::add_run_command(app);
  anchoring_app::add_import_kth_command(app);
  anchoring_app::add_blackboard_command(app);
  anchoring_app::add_evaluate_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "anchoring: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
