// A recorded run of the CPG network: time, the 18 oscillator states and the 18 joint targets,
// and the lags and duty factors measured from it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "boogie/common/robot.hpp"
#include "boogie/core/controller.hpp"

namespace boogie::cli {

enum class NumberType : std::uint8_t { kFloat, kFixed };

struct CpgRunSpec {
  core::ControllerConfig config{};
  core::Gait gait = core::Gait::kTripod;
  double duration_s = 10.0;
  std::uint64_t seed = 1;
  double mu = 1.0;
  double theta_hk_rad = 0.0;
  NumberType number = NumberType::kFloat;
};

struct CpgSample {
  double t_s;
  std::array<double, robot::kNumJoints> x;
  std::array<double, robot::kNumJoints> y;
  std::array<double, robot::kNumJoints> q_ref_rad;
};

struct CpgSummary {
  std::array<double, robot::kNumLegs> lag_cycles{};     ///< last full cycle, each leg against leg 1
  std::array<double, robot::kNumLegs> duty_factor{};    ///< over the last half of the run
  double worst_lag_error_deg = 360.0;                   ///< over cycles in the last half of the run
  double locked_at_s = -1.0;                            ///< <0: not within 3° by the end
};

/// Starts every oscillator at x = 0, y uniform in [−1, 1] from the seed (thesis 3.2.4), runs the
/// controller with ideal joints, and records every tick.
std::vector<CpgSample> run_cpg(const CpgRunSpec& spec);
CpgSummary summarise(const std::vector<CpgSample>& trace, core::Gait gait);

/// CSV with a header: t_s, then x_ and y_ of each oscillator, then q_ref_..._rad of each joint.
std::string to_csv(const std::vector<CpgSample>& trace);
/// Column name stem of a joint, e.g. "L1_hip".
std::string joint_name(std::size_t joint_index);

}  // namespace boogie::cli
