// What the firmware runs each tick, as the command line chooses it: the two-layer CPG with a
// fixed μ and θ_h^k or with an exported policy setting them (core::PolicyRunner, 20 Hz), or the
// thesis' scripted validation gait (section 5.3); made into the core's control law.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "boogie/core/control_law.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/fw/policy_blob.hpp"

namespace boogie::fw {

enum class ControllerKind : std::uint8_t {
  kCpg,         ///< the two-layer CPG: fixed μ and θ_h^k, or a policy's
  kValidation,  ///< the thesis' scripted tripod (section 5.3)
};

struct ControlSpec {
  ControllerKind controller = ControllerKind::kCpg;
  core::ControllerConfig control{};
  core::Gait gait = core::Gait::kTripod;
  double mu = 1.0;
  std::optional<double> theta_hk_rad;  ///< default: aligned with the gait (core::aligned_theta_hk_rad)
  /// The exported policy (kCpg only): it sets μ and θ_h^k from its first action on; until then
  /// the CPG runs on its a = 0 input (mu and theta_hk_rad are not used).
  std::shared_ptr<const QuantisedPolicy> policy;
};

/// What the controller holds after a tick, for telemetry on the desktop (the MCU core never sees
/// it): the oscillators as the CPG holds them, the CPG input in force and the policy's latest action.
struct ControlState {
  bool cpg = false;  ///< false: the validation gait (no oscillators, no input)
  std::array<double, robot::kNumJoints> x{};  ///< oscillator outputs [-], leg-major
  std::array<double, robot::kNumJoints> y{};  ///< oscillator states [-]
  core::CpgInput<double> input{};             ///< μ [-] and θ_h^k [rad] in force
  double duty_factor = 0.0;                   ///< β in force [-]
  std::uint32_t actions_done = 0;             ///< actions the policy has given so far (0: none yet, or no policy)
  std::size_t action_size = 0;                ///< 0: no policy
  std::array<double, core::kMaxPolicyActions> action{};  ///< the latest, as the network gave it, in [-1, 1]
  core::RobotMode mode = core::RobotMode::kIdle;  ///< the mode machine's
  core::MotionCommand<double> command{};          ///< the host's command in force (clamped, ramped)
};

/// The control law `spec` chooses (the policy's weights are viewed in place: `spec.policy` must
/// outlive it).
core::ControlLaw<double> control_law(const ControlSpec& spec);

/// The hip height the validation gait's IK holds: that of a leg with knee 0 and ankle −90°, foot
/// on the ground [m].
double validation_hip_height_m();

/// What `law` holds after a tick, for telemetry.
ControlState control_state(const core::ControlLaw<double>& law);

}  // namespace boogie::fw
