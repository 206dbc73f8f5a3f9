// What the firmware computes each tick, chosen at start-up: the two-layer CPG with a fixed μ and
// θ_h^k, the CPG with an exported policy setting them (PolicyRunner, 20 Hz, int16 weights), or
// the thesis' scripted validation gait (section 5.3). The runner (firmware_runner.hpp) ticks it;
// the ports only choose which.
#pragma once

#include <cstdint>
#include <optional>

#include "boogie/core/controller.hpp"
#include "boogie/core/policy_io.hpp"
#include "boogie/core/policy_net.hpp"
#include "boogie/core/policy_runner.hpp"
#include "boogie/core/validation_gait.hpp"

namespace boogie::core {

/// Where a tick is, for a caller that times its parts (the MCU's instruction counts).
enum class TickStage : std::uint8_t {
  kPolicyBegin,   ///< the policy's slice of the tick starts
  kPolicyEnd,     ///< ... and ends
  kCommandsMade,  ///< the six command frames are made; the driver sends them next
};

/// A probe that does nothing: what the product passes.
struct NoProbe {
  constexpr void operator()(TickStage) const {}
};

/// The validation gait's one parameter: the hips' height above the ground that its IK holds [m].
struct ValidationGaitSpec {
  double hip_height_m = 0.0;
};

template <Scalar T>
class ControlLaw {
 public:
  using Policy = PolicyRunner<std::int16_t, T>;

  /// The CPG on `gait`, at `input` until set_input() changes it. `config` must have passed validate().
  ControlLaw(const ControllerConfig& config, Gait gait, const CpgInput<T>& input) : input_(input) {
    cpg_.emplace(config, gait);
    cpg_->reset(input_);
  }
  /// The CPG with a policy setting its input from its first action on; until then the mapping's
  /// a = 0 input. `net` must fit the mapping (the loader checks) and outlive this.
  ControlLaw(const ControllerConfig& config, Gait gait, const NetView<std::int16_t>& net, const ActionMapping& mapping) {
    cpg_.emplace(config, gait);
    policy_.emplace(net, mapping);
    input_ = policy_->input();
    cpg_->reset(input_);
  }
  /// The validation gait (no oscillators, no input).
  ControlLaw(const ControllerConfig& config, const ValidationGaitSpec& validation) { validation_.emplace(config, validation.hip_height_m); }

  /// Before the first tick: the initial pose's targets (the robot is placed in it).
  const TickOutput<T>& output() const { return validation_ ? validation_->output() : cpg_->output(); }

  /// The CPG's amplitude and lags from the next tick on (the validation gait has none; a policy
  /// sets its own each tick).
  void set_input(const CpgInput<T>& input) { input_ = input; }

  /// Control tick `tick` on what the node decoded: the policy's slice (if any), then the CPG and
  /// PD (or the validation gait). `probe` is called around the policy's slice.
  template <class Probe = NoProbe>
  const TickOutput<T>& tick(std::uint32_t tick, const JointSensors<T>& joints, const BodySensors<T>& body, Probe&& probe = {}) {
    if (validation_) return validation_->tick(joints);
    if (policy_) {
      probe(TickStage::kPolicyBegin);
      input_ = policy_->tick(tick, joints, body);
      probe(TickStage::kPolicyEnd);
    }
    return cpg_->tick(joints, input_);
  }

  /// The CPG controller (null for the validation gait), the policy (null without one), and the
  /// CPG input in force.
  const Controller<T>* cpg() const { return cpg_ ? &*cpg_ : nullptr; }
  const Policy* policy() const { return policy_ ? &*policy_ : nullptr; }
  const CpgInput<T>& input() const { return input_; }

 private:
  std::optional<Controller<T>> cpg_;
  std::optional<Policy> policy_;
  std::optional<ValidationGait<T>> validation_;
  CpgInput<T> input_{};
};

}  // namespace boogie::core
