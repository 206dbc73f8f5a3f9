// What the policy sees and what its actions do, defined once for the training environment
// (sim/env, in double) and the firmware (float on the MCU).
//
// The observation is the thesis' (4.4.1) without the trunk's position and velocity: the firmware
// hears no frame that carries them (the robot has no sensor for them). In order: the 18 measured
// joint torques, roll/pitch/yaw, their rates, the 6 foot contacts, the 18 joint angles, the 18
// joint rates, then (a command-conditioned policy) the host's command in force, then the previous
// action; each element scaled to [−1, 1] and clipped.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "boogie/common/robot.hpp"
#include "boogie/common/scalar.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/core/cpg.hpp"
#include "boogie/core/motion.hpp"

namespace boogie::core {

/// What the firmware knows of the body besides the joint angles and rates.
template <Scalar T>
struct BodySensors {
  std::array<T, robot::kNumJoints> tau_Nm{};  ///< measured by the servos
  std::array<T, 3> rpy_rad{};
  std::array<T, 3> rate_rad_s{};
  std::array<bool, robot::kNumLegs> contact{};
};

enum class ActionSpace : std::uint8_t {
  kFull = 0,    ///< 7: μ and θ_h^k of every leg (4.4.2)
  kTripod = 1,  ///< 3: μ, θ of the even legs (2, 4, 6), θ of the odd legs (1, 3, 5) (thesis 6.1)
  kTripodCommand = 2,  ///< kTripod's three, the policy also observing the host's command (vx, ωz)
};
inline constexpr std::uint8_t kActionSpaceCount = 3;

constexpr std::size_t action_size(ActionSpace a) { return a == ActionSpace::kFull ? 1 + robot::kNumLegs : 3; }
constexpr bool observes_command(ActionSpace a) { return a == ActionSpace::kTripodCommand; }

inline constexpr std::size_t kObservationBase = robot::kNumJoints + 3 + 3 + robot::kNumLegs + 2 * robot::kNumJoints;
inline constexpr std::size_t kCommandObservations = 2;  ///< vx, ωz
constexpr std::size_t observation_size(ActionSpace a) {
  return kObservationBase + (observes_command(a) ? kCommandObservations : 0) + action_size(a);
}
inline constexpr std::size_t kMaxObservation = kObservationBase + 1 + robot::kNumLegs;
static_assert(observation_size(ActionSpace::kTripodCommand) <= kMaxObservation);

/// Scales of the observation: each value is divided by its scale, then clipped to [−1, 1].
struct ObservationScale {
  static constexpr double kAttitude_rad[3] = {0.7854, 0.7854, 1.5708};  ///< the isdone limits (thesis 4.6)
  static constexpr double kTrunkRate_rad_s = 5.0;
  static constexpr double kJointRate_rad_s = 10.0;
  /// The command, by the earth bounds (core::MotionConfig): under other gravities the Froude-scaled
  /// command reads smaller, as the gait it asks for is slower.
  static constexpr double kCommandSpeed_mps = 0.35;
  static constexpr double kCommandYawRate_rad_s = 0.6;
};

template <Scalar T>
constexpr T clip_unit(T v) {
  if (!is_finite(v)) return T{};
  return clamp(v, lit<T>(-1.0), lit<T>(1.0));
}

/// Writes observation_size(a) values to `out`; `prev_action` holds action_size(a) values;
/// `command` (the host's, in force) is read only where the space observes it.
template <Scalar T>
constexpr void observe(const JointSensors<T>& joints, const BodySensors<T>& body, ActionSpace a, const T* prev_action, T* out,
                       const MotionCommand<T>& command = {}) {
  // The scales in T, made at compile time (at run time they would be double arithmetic, which
  // the M4F emulates in software).
  constexpr std::array<T, 3> kAttitudeScale{lit<T>(1.0 / ObservationScale::kAttitude_rad[0]), lit<T>(1.0 / ObservationScale::kAttitude_rad[1]),
                                            lit<T>(1.0 / ObservationScale::kAttitude_rad[2])};
  constexpr auto kMid = [] {  // the middle of each joint's range, and 2 / its span
    std::array<T, robot::kJointsPerLeg> v{};
    for (std::size_t j = 0; j < v.size(); ++j) v[j] = from_double<T>(robot::joint_range(static_cast<robot::Joint>(j)).mid_rad());
    return v;
  }();
  constexpr auto kInverseHalfSpan = [] {
    std::array<T, robot::kJointsPerLeg> v{};
    for (std::size_t j = 0; j < v.size(); ++j) v[j] = from_double<T>(2.0 / robot::joint_range(static_cast<robot::Joint>(j)).span_rad());
    return v;
  }();
  std::size_t k = 0;
  for (T t : body.tau_Nm) out[k++] = clip_unit(t * lit<T>(1.0 / robot::kServoTorqueLimit_Nm));
  for (std::size_t i = 0; i < 3; ++i) out[k++] = clip_unit(body.rpy_rad[i] * kAttitudeScale[i]);
  for (T r : body.rate_rad_s) out[k++] = clip_unit(r * lit<T>(1.0 / ObservationScale::kTrunkRate_rad_s));
  for (bool c : body.contact) out[k++] = c ? lit<T>(1.0) : lit<T>(-1.0);
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    const std::size_t joint = j % robot::kJointsPerLeg;
    out[k++] = clip_unit((joints.q_rad[j] - kMid[joint]) * kInverseHalfSpan[joint]);
  }
  for (T qd : joints.qd_rad_s) out[k++] = clip_unit(qd * lit<T>(1.0 / ObservationScale::kJointRate_rad_s));
  if (observes_command(a)) {
    out[k++] = clip_unit(command.vx_mps * lit<T>(1.0 / ObservationScale::kCommandSpeed_mps));
    out[k++] = clip_unit(command.wz_rad_s * lit<T>(1.0 / ObservationScale::kCommandYawRate_rad_s));
  }
  for (std::size_t i = 0; i < action_size(a); ++i) out[k++] = prev_action[i];
}

/// How actions in [−1, 1] become the CPG's input. Residual: a = 0 is μ_nominal and the gait's
/// lag θ_nominal, a = ±1 is ± the span. Otherwise the thesis' mapping, μ = (a + 1)/2 · μ_max and
/// θ = a · θ_max. θ is clamped to ±θ_max, μ to [0, μ_max]. The CPG gets the smoothed action
/// u ← u + k·(a − u) (k = smoothing, in (0, 1]).
struct ActionMapping {
  ActionSpace space = ActionSpace::kTripod;
  bool residual = false;
  double mu_nominal = 1.0;
  double mu_span = 0.5;
  double mu_max = robot::kPi;
  double theta_nominal_rad = 0.0;
  double theta_span_rad = robot::kPi / 6.0;
  double theta_max_rad = 2.0 * robot::kPi / 3.0;
  double smoothing = 1.0;
  std::uint16_t period_ticks = 50;  ///< one action per this many control ticks (T_sample)
};

/// ActionMapping in the tick's number type (converted once, at set-up).
template <Scalar T>
struct ActionMap {
  ActionSpace space;
  bool residual;
  T mu_nominal, mu_span, mu_max, theta_nominal_rad, theta_span_rad, theta_max_rad, smoothing;

  static constexpr ActionMap from(const ActionMapping& m) {
    return {m.space, m.residual, from_double<T>(m.mu_nominal), from_double<T>(m.mu_span), from_double<T>(m.mu_max),
            from_double<T>(m.theta_nominal_rad), from_double<T>(m.theta_span_rad), from_double<T>(m.theta_max_rad),
            from_double<T>(m.smoothing)};
  }

  /// The CPG input of a (smoothed) action of action_size(space) values.
  constexpr CpgInput<T> to_cpg_input(const T* a) const {
    CpgInput<T> in{};
    const T mu = residual ? mu_nominal + a[0] * mu_span : lit<T>(0.5) * (a[0] + lit<T>(1.0)) * mu_max;
    in.mu = clamp(mu, T{}, mu_max);
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const bool even_leg = leg % 2 == 1;  // legs 2, 4, 6 counted from 1
      const T v = space == ActionSpace::kFull ? a[1 + leg] : (even_leg ? a[1] : a[2]);
      const T theta = residual ? theta_nominal_rad + v * theta_span_rad : v * theta_max_rad;
      in.theta_hk_rad[leg] = clamp(theta, -theta_max_rad, theta_max_rad);
    }
    return in;
  }
};

}  // namespace boogie::core
