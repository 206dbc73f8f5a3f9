// `boogie cpg`: integrates the CPG network alone and writes its trace (and a plot).
#pragma once

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_cpg_command(CLI::App& app);

}  // namespace boogie::cli
