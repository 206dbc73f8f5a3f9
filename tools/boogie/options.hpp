// The options `boogie cpg` and `boogie walk` share (gait, preset, amplitude, lag, duration, seed),
// registered once and checked once: an option turns into its value or a std::runtime_error with a
// one-line message naming the option and what it accepts.
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "boogie/core/controller.hpp"

namespace boogie::cli {

struct GaitOptions {
  std::string gait = "tripod";
  std::string preset = "default";
  double mu = 1.0;
  double theta_hk_rad = -1.0;  ///< < 0: the lag that centres the knee's lift in the swing
  double duration_s = 10.0;
  std::uint64_t seed = 1;
};

/// Registers --gait, --preset, --mu, --theta-hk, --duration and --seed on `cmd`.
void add_gait_options(CLI::App& cmd, GaitOptions& options, const std::string& seed_help);

struct GaitChoice {
  core::Gait gait;
  core::ControllerConfig config;  ///< the preset
  double mu;
  double theta_hk_rad;            ///< given, or aligned with the gait and the preset's step
  double duration_s;
};

/// Checks the gait, preset, duration (0, 3600] s and μ in [0, mu_max].
GaitChoice resolve(const GaitOptions& options);

/// core::validate(), as an error naming the field.
void require_valid(const core::ControllerConfig& config);

}  // namespace boogie::cli
