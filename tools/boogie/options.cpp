#include "options.hpp"

#include <stdexcept>

namespace boogie::cli {

core::Gait require_gait(const std::string& name) {
  core::Gait gait{};
  if (!core::parse_gait(name, gait)) throw std::runtime_error("unknown gait '" + name + "' (tripod, ripple or wave)");
  return gait;
}

core::ControllerConfig require_preset(const std::string& name) {
  if (name == "thesis") return core::ControllerConfig::thesis();
  if (name != "default") throw std::runtime_error("unknown preset '" + name + "' (thesis or default)");
  return core::ControllerConfig{};
}

void require_duration(double duration_s) {
  if (!(duration_s > 0.0 && duration_s <= 3600.0)) {
    throw std::runtime_error("duration must be in (0, 3600] s, got " + std::to_string(duration_s));
  }
}

void require_mu(double mu, const core::ControllerConfig& config) {
  if (!(mu >= 0.0 && mu <= config.mu_max)) {
    throw std::runtime_error("mu must be in [0, " + std::to_string(config.mu_max) + "], got " + std::to_string(mu));
  }
}

void require_valid(const core::ControllerConfig& config) {
  if (const auto err = core::validate(config); err != core::ConfigError::kOk) {
    throw std::runtime_error(std::string("invalid configuration: ") + core::config_error_field(err));
  }
}

}  // namespace boogie::cli
