// `boogie fw`: the firmware's Linux port as a process, a node on the robot's CAN buses.
#pragma once

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_fw_command(CLI::App& app);

}  // namespace boogie::cli
