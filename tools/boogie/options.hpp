// Checks shared by the subcommands: each turns an option into its value or throws
// std::runtime_error with a one-line message naming the option and what it accepts.
#pragma once

#include <string>

#include "boogie/core/controller.hpp"

namespace boogie::cli {

core::Gait require_gait(const std::string& name);
/// "default" or "thesis".
core::ControllerConfig require_preset(const std::string& name);
/// In (0, 3600] s.
void require_duration(double duration_s);
/// In [0, config.mu_max].
void require_mu(double mu, const core::ControllerConfig& config);
/// core::validate(), as an error naming the field.
void require_valid(const core::ControllerConfig& config);

}  // namespace boogie::cli
