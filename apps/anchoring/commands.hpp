#pragma once
// Subcommands of the `anchoring` program. Each lives in its own source file
// and adds itself to the CLI11 application; main.cpp only calls these.

#include <CLI/CLI.hpp>

namespace anchoring_app {

}  // namespace anchoring_app
