// What the firmware runs each tick, chosen at start-up: the two-layer CPG with a fixed μ and
// θ_h^k or with an exported policy setting them (core::PolicyRunner, 20 Hz), or the thesis'
// scripted validation gait (section 5.3).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "boogie/common/kinematics.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/core/policy_runner.hpp"
#include "boogie/core/validation_gait.hpp"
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
};

/// Drives either controller through one interface.
class Driver {
 public:
  explicit Driver(const ControlSpec& spec) {
    if (spec.controller == ControllerKind::kValidation) {
      validation_.emplace(spec.control, validation_hip_height_m());
    } else {
      cpg_.emplace(spec.control, spec.gait);
      core::CpgInput<double> input{spec.mu, {}};
      const double theta = spec.theta_hk_rad.value_or(core::aligned_theta_hk_rad(core::gait_pattern(spec.gait).duty_factor, spec.control.step.lift_fraction));
      for (double& t : input.theta_hk_rad) t = theta;
      if (spec.policy) {
        policy_blob_ = spec.policy;
        policy_.emplace(policy_blob_->view(), policy_blob_->mapping);
        input = policy_->input();
      }
      input_ = input;
      cpg_->reset(input_);
    }
  }

  /// The hip height the validation gait's IK holds: that of a leg with knee 0 and ankle −90°,
  /// foot on the ground.
  static double validation_hip_height_m() {
    const auto pts = kinematics::leg_points<double>(0, 0.0, 0.0, -0.5 * robot::kPi);
    return -pts.foot.z + robot::kFootRadius_m;
  }

  /// Before the first tick: the initial pose's targets (the robot is placed in it).
  const core::TickOutput<double>& output() const { return validation_ ? validation_->output() : cpg_->output(); }

  /// The CPG's amplitude and lags from the next tick on (the validation gait has none; a policy
  /// sets its own).
  void set_input(const core::CpgInput<double>& input) { input_ = input; }

  /// Control tick `tick`: the policy's step (if any) on the sensors, then the controller's.
  const core::TickOutput<double>& tick(std::uint32_t tick, const core::JointSensors<double>& s, const core::BodySensors<double>& body) {
    if (validation_) return validation_->tick(s);
    if (policy_) input_ = policy_->tick(tick, s, body);
    return cpg_->tick(s, input_);
  }

  ControlState state() const {
    ControlState c;
    if (!cpg_) return c;
    c.cpg = true;
    const auto& osc = cpg_->cpg().states();
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      c.x[i] = osc[i].x;
      c.y[i] = osc[i].y;
    }
    c.input = input_;
    c.duty_factor = cpg_->cpg().duty_factor();
    if (policy_) {
      c.actions_done = policy_->actions_done();
      c.action_size = policy_->action_count();
      c.action = policy_->action();
    }
    return c;
  }


 private:
  std::shared_ptr<const QuantisedPolicy> policy_blob_;
  std::optional<core::PolicyRunner<std::int16_t, double>> policy_;
  std::optional<core::Controller<double>> cpg_;
  std::optional<core::ValidationGait<double>> validation_;
  core::CpgInput<double> input_{};
};

}  // namespace boogie::fw
