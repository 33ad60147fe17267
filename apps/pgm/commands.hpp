#pragma once
// Subcommands of the `pgm` program. Each lives in its own source file and
// adds itself to the CLI11 application; main.cpp only calls these.

#include <CLI/CLI.hpp>

namespace pgm_app {

void add_infer_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_evaluate_command(CLI::App& app);
void add_predict_command(CLI::App& app);
void add_crossval_command(CLI::App& app);
void add_methods_command(CLI::App& app);

}  // namespace pgm_app
