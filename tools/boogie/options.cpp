#include "options.hpp"

#include <stdexcept>

#include "boogie/core/joint_map.hpp"

namespace boogie::cli {

void add_gait_options(CLI::App& cmd, GaitOptions& o, const std::string& seed_help) {
  cmd.add_option("--gait", o.gait, "tripod, ripple or wave")->capture_default_str();
  cmd.add_option("--preset", o.preset, "controller preset: default, or thesis (every thesis value, identity joint map)")
      ->capture_default_str();
  cmd.add_option("--mu", o.mu, "oscillator amplitude mu [-]")->capture_default_str();
  cmd.add_option("--theta-hk", o.theta_hk_rad,
                 "hip-to-knee lag of every leg [rad]; default: the lag that centres the knee's lift in the swing");
  cmd.add_option("--duration", o.duration_s, "simulated time [s], in (0, 3600]")->capture_default_str();
  cmd.add_option("--seed", o.seed, seed_help)->capture_default_str();
}

GaitChoice resolve(const GaitOptions& o) {
  GaitChoice c{};
  if (!core::parse_gait(o.gait, c.gait)) throw std::runtime_error("unknown gait '" + o.gait + "' (tripod, ripple or wave)");
  if (o.preset == "thesis") c.config = core::ControllerConfig::thesis();
  else if (o.preset != "default") throw std::runtime_error("unknown preset '" + o.preset + "' (thesis or default)");
  if (!(o.duration_s > 0.0 && o.duration_s <= 3600.0)) {
    throw std::runtime_error("duration must be in (0, 3600] s, got " + std::to_string(o.duration_s));
  }
  if (!(o.mu >= 0.0 && o.mu <= c.config.mu_max)) {
    throw std::runtime_error("mu must be in [0, " + std::to_string(c.config.mu_max) + "], got " + std::to_string(o.mu));
  }
  c.mu = o.mu;
  c.duration_s = o.duration_s;
  c.theta_hk_rad = o.theta_hk_rad >= 0.0
                       ? o.theta_hk_rad
                       : core::aligned_theta_hk_rad(core::gait_pattern(c.gait).duty_factor, c.config.step.lift_fraction);
  return c;
}

void require_valid(const core::ControllerConfig& config) {
  if (const auto err = core::validate(config); err != core::ConfigError::kOk) {
    throw std::runtime_error(std::string("invalid configuration: ") + core::config_error_field(err));
  }
}

}  // namespace boogie::cli
