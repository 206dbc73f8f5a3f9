// `boogie train`: trains the policy against the simulator; `boogie eval`: scores a policy.
#pragma once

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_train_command(CLI::App& app);
void add_eval_command(CLI::App& app);

}  // namespace boogie::cli
