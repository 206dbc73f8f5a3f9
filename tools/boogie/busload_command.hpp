// `boogie busload`: each CAN bus's worst-case load from the protocol and a topology.
#pragma once

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_busload_command(CLI::App& app);

}  // namespace boogie::cli
