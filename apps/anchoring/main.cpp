// anchoring: the context-aware anchoring system from the command line.
#include "anchoring/version.hpp"
#include "cli_main.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"anchoring: context-aware 3D object anchoring for mobile robots"};
  app.require_subcommand(1);
  cli_main::add_version_flag(app, "anchoring", ANCHORING_VERSION_STRING);
  anchoring_app::add_simulate_command(app);
  anchoring_app::add_inspect_command(app);
  anchoring_app::add_train_command(app);
  anchoring_app::add_run_command(app);
  anchoring_app::add_import_kth_command(app);
  anchoring_app::add_export_crfd_command(app);
  anchoring_app::add_blackboard_command(app);
  anchoring_app::add_evaluate_command(app);
  anchoring_app::add_import_bag_command(app);
  anchoring_app::add_export_bag_command(app);
  return cli_main::run(app, argc, argv, "anchoring");
}
