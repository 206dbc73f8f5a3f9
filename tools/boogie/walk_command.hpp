// `boogie walk`: the firmware walks the ODE plant and writes what happened; `boogie sim`: the
// same plant side, with the firmware in another process.
#pragma once

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_walk_command(CLI::App& app);
/// `boogie sim`: the plant and its nodes alone, the firmware being another process (`boogie fw`).
void add_sim_command(CLI::App& app);

}  // namespace boogie::cli
