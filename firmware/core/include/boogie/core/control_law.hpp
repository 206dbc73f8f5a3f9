// What the firmware computes each tick, chosen at start-up: the two-layer CPG with a fixed μ and
// θ_h^k, the CPG with an exported policy setting them (PolicyRunner, 20 Hz, int16 weights), or
// the thesis' scripted validation gait (section 5.3). The runner (firmware_runner.hpp) ticks it;
// the ports only choose which. The CPG obeys the host (motion.hpp): its mode machine chooses the
// pose or the gait, and the command sets the strides and the lift.
#pragma once

#include <cstdint>
#include <optional>

#include "boogie/core/controller.hpp"
#include "boogie/core/motion.hpp"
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

  /// The CPG on `gait`, at `input` (μ, lags) until set_input() changes it. `config` must have
  /// passed validate().
  ControlLaw(const ControllerConfig& config, Gait gait, const CpgInput<T>& input)
      : modes_(config.motion, config.rate_hz), heading_(config.motion, config.rate_hz), strides_(StrideMap<T>::from(config.motion)), aligned_lag_(aligned_lags(config)), gait_(gait),
        input_(input) {
    cpg_.emplace(config, gait);
    start_cpg();
  }
  /// The CPG with a policy setting its μ and lags from its first action on; until then the
  /// mapping's a = 0 input. `net` must fit the mapping (the loader checks) and outlive this. The
  /// policy acts while the CPG walks `gait`; on another gait the host chose, the CPG walks at that
  /// gait's aligned lags and μ = 1.
  ControlLaw(const ControllerConfig& config, Gait gait, const NetView<std::int16_t>& net, const ActionMapping& mapping)
      : modes_(config.motion, config.rate_hz), heading_(config.motion, config.rate_hz), strides_(StrideMap<T>::from(config.motion)), aligned_lag_(aligned_lags(config)), gait_(gait),
        policy_gait_(gait) {
    cpg_.emplace(config, gait);
    policy_.emplace(net, mapping);
    input_ = policy_->input();
    start_cpg();
  }
  /// The validation gait (no oscillators, no input, no host).
  ControlLaw(const ControllerConfig& config, const ValidationGaitSpec& validation)
      : modes_(config.motion, config.rate_hz), heading_(config.motion, config.rate_hz), strides_(StrideMap<T>::from(config.motion)) {
    validation_.emplace(config, validation.hip_height_m);
  }

  /// Before the first tick: the initial pose's targets (the robot is placed in it).
  const TickOutput<T>& output() const { return validation_ ? validation_->output() : cpg_->output(); }

  /// The CPG's amplitude and lags from the next tick on (the validation gait has none; a policy
  /// sets its own each tick).
  void set_input(const CpgInput<T>& input) { input_ = input; }

  /// Control tick `tick` on what the node decoded: the host's frames through the mode machine,
  /// the policy's slice (if any), then the CPG and PD (or the validation gait), the targets glided
  /// to a posture while standing up or sitting down. `probe` is called around the policy's slice.
  template <class Probe = NoProbe>
  const TickOutput<T>& tick(std::uint32_t tick, const JointSensors<T>& joints, const BodySensors<T>& body, const HostInbox& host = {},
                            Probe&& probe = {}) {
    if (validation_) return validation_->tick(joints);
    const MotionCommand<T> observed = modes_.command();  // the policy observes the command the tick begins with
    const bool mode_changed = modes_.tick(host, tick);
    if (mode_changed && modes_.mode() == RobotMode::kStandingUp) posture_from_ = joints.q_rad;
    follow_gait();
    const bool walking = modes_.mode() == RobotMode::kWalk && modes_.activity() == lit<T>(1.0);
    heading_.tick(tick, walking, modes_.command().wz_rad_s, body.rate_rad_s[2]);
    if (policy_) {
      probe(TickStage::kPolicyBegin);
      const CpgInput<T>& acted = policy_->tick(tick, joints, body, observed);
      probe(TickStage::kPolicyEnd);
      if (gait_ == policy_gait_) input_ = acted;
    }
    if (host_work_tick(tick)) follow_command();
    if (cpg_->reflex_due()) cpg_->feel({walking, &joints.q_rad, &body.contact, &body.rpy_rad});
    cpg_->advance(input_);
    glide_posture();
    return cpg_->drive(joints);
  }

  /// The mode machine: the robot's mode, the command in force, the host's counts.
  const ModeMachine<T>& modes() const { return modes_; }
  /// False in IDLE and SAFE: the node then sends zero torque with the servos disabled.
  bool servos_on() const { return validation_ || modes_.servos_on(); }
  Gait gait() const { return gait_; }

  /// The CPG controller (null for the validation gait), the policy (null without one), and the
  /// CPG input in force.
  const Controller<T>* cpg() const { return cpg_ ? &*cpg_ : nullptr; }
  const Policy* policy() const { return policy_ ? &*policy_ : nullptr; }
  const CpgInput<T>& input() const { return input_; }

 private:
  void start_cpg() {
    cpg_->set_shape(strides_.shape(modes_.command(), modes_.activity()));  // the hold's trim is 0 yet
    cpg_->reset(input_);
    shaped_for_ = modes_.command();
    shaped_activity_ = modes_.activity();
  }

  /// The command's strides and lift, made again only when the command, the activity or the
  /// heading hold's trim moved (in steady walking, once a heading period: a tick's budget on the
  /// MCU is tight).
  void follow_command() {
    MotionCommand<T> held = modes_.command();
    held.wz_rad_s = held.wz_rad_s + heading_.trim();
    if (held.vx_mps == shaped_for_.vx_mps && held.wz_rad_s == shaped_for_.wz_rad_s && modes_.activity() == shaped_activity_) return;
    shaped_for_ = held;
    shaped_activity_ = modes_.activity();
    cpg_->set_shape(strides_.shape(held, shaped_activity_));
  }

  /// A gait the host chose: the CPG glides there; without the policy's gait, at its aligned lags.
  void follow_gait() {
    Gait g = gait_;
    if (!modes_.gait_requested(g) || g == gait_) return;
    gait_ = g;
    cpg_->set_gait(g);
    if (policy_ && g == policy_gait_) return;
    const T theta = aligned_lag_[static_cast<std::size_t>(g)];
    if (policy_) input_.mu = lit<T>(1.0);
    for (T& t : input_.theta_hk_rad) t = theta;
  }

  /// While standing up, the targets glide from the pose the robot was in to the stand pose (the
  /// CPG's at zero activity); while sitting down from there to the sit pose, and stay in SIT.
  void glide_posture() {
    const RobotMode m = modes_.mode();
    if (m != RobotMode::kStandingUp && m != RobotMode::kSittingDown && m != RobotMode::kSit) return;
    const T p = modes_.posture_progress();
    const T w = p * p * (lit<T>(3.0) - lit<T>(2.0) * p);  // smoothstep: no jerk at either end
    std::array<T, robot::kNumJoints> q = cpg_->output().q_ref_rad;
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      const T sit = kSit[i % robot::kJointsPerLeg];
      if (m == RobotMode::kStandingUp) {
        q[i] = posture_from_[i] + w * (q[i] - posture_from_[i]);
      } else {
        q[i] = q[i] + (m == RobotMode::kSit ? lit<T>(1.0) : w) * (sit - q[i]);
      }
    }
    cpg_->set_targets(q);
  }

  static constexpr std::array<T, robot::kJointsPerLeg> kSit{lit<T>(kSitPose_rad[0]), lit<T>(kSitPose_rad[1]), lit<T>(kSitPose_rad[2])};
  /// Each gait's aligned lag for the configuration's lift (set-up only).
  static std::array<T, kAllGaits.size()> aligned_lags(const ControllerConfig& config) {
    std::array<T, kAllGaits.size()> lags{};
    for (Gait g : kAllGaits) {
      lags[static_cast<std::size_t>(g)] = from_double<T>(aligned_theta_hk_rad(gait_pattern(g).duty_factor, config.step.lift_fraction));
    }
    return lags;
  }

  ModeMachine<T> modes_;
  HeadingHold<T> heading_;
  StrideMap<T> strides_;
  std::array<T, kAllGaits.size()> aligned_lag_{};
  Gait gait_ = Gait::kTripod;
  Gait policy_gait_ = Gait::kTripod;
  std::array<T, robot::kNumJoints> posture_from_{};
  MotionCommand<T> shaped_for_{};
  T shaped_activity_{};
  std::optional<Controller<T>> cpg_;
  std::optional<Policy> policy_;
  std::optional<ValidationGait<T>> validation_;
  CpgInput<T> input_{};
};

}  // namespace boogie::core
