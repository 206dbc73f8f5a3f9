// `boogie export`: a trained policy to the firmware's inference-only form (blob and header).
#pragma once

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_export_command(CLI::App& app);

}  // namespace boogie::cli
