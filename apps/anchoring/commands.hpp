#pragma once
// Subcommands of the `anchoring` program. Each lives in its own source file
// and adds itself to the CLI11 application; main.cpp only calls these.

#include <CLI/CLI.hpp>

namespace anchoring_app {

// anchoring simulate --out DIR [--scenes N] [--seed S] [options] (simulate_command.cpp).
void add_simulate_command(CLI::App& app);
// anchoring inspect RECORDING... (inspect_command.cpp).
void add_inspect_command(CLI::App& app);

// anchoring import-kth DIR --out DATASET [--context-range R] (import_kth_command.cpp).
void add_import_kth_command(CLI::App& app);

}  // namespace anchoring_app
