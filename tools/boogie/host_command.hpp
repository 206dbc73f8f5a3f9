// `boogie host`: the host (a mission computer or an operator) as a process, a node on the robot's
// CAN bus beside `boogie sim` and `boogie fw`.
#pragma once

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_host_command(CLI::App& app);

}  // namespace boogie::cli
