// `boogie log`: LCM logs (a run's telemetry.lcmlog) and candump logs (a run's can*.log) to CSV.
#pragma once

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_log_command(CLI::App& app);

}  // namespace boogie::cli
