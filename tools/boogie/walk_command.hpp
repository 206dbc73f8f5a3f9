// `boogie walk`: the firmware core walks the ODE plant, lock-stepped, and writes what happened.
#pragma once

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_walk_command(CLI::App& app);

}  // namespace boogie::cli
