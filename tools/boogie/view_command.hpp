// `boogie view DIR`: a run's 3D replay in the browser. Converts DIR/telemetry.lcmlog (replay.hpp),
// then serves the bundled page (web/viewer, built into the build tree) and /replay.json on
// 127.0.0.1 until SIGINT or SIGTERM.
#pragma once

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_view_command(CLI::App& app);

}  // namespace boogie::cli
