// From oscillator outputs to joint targets: a per-joint affine map clamped to the joint range.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "boogie/common/math.hpp"
#include "boogie/common/robot.hpp"
#include "boogie/common/scalar.hpp"

namespace boogie::core {

/// q_ref = clamp(offset + gain·x, joint range); q̇_ref = gain·ẋ inside the range, 0 when clamped,
/// and 0 while the target falls if `feeds_descent` is false.
template <Scalar T>
struct JointMap {
  T offset_rad;
  T gain_rad;  ///< [rad per unit of oscillator output]
  /// False for the default knee: its foot is set down, not driven down. The PD then lowers it
  /// behind the target with its own time constant (Kd/Kp ≈ 31 ms) instead of at the oscillator's
  /// speed; driven at that speed, a landing tripod hit the ground with its rotors' momentum and
  /// threw the trunk up, so that every foot left the ground for 10-40 ms (docs/ARCHITECTURE.md).
  bool feeds_descent = true;
};

/// Hip, knee, ankle; the same for every leg.
template <Scalar T>
using JointMapTable = std::array<JointMap<T>, robot::kJointsPerLeg>;

enum class JointMapping : std::uint8_t {
  /// Thesis: x is the angle in rad (offset 0, gain 1), still clamped to the range. With μ = 1
  /// the hip overshoots its ±45° and the ankle sits on its −60° stop; kept for comparison.
  kIdentity,
  /// Default, shaped by StepShape: feet lift in swing and push in stance. Hip: ±34° stride at
  /// μ = 1 (±26° for the tripod). Knee: lifts from its 0° stop (to 14°) only during the middle 85%
  /// of the swing, and is set down rather than driven down; the tibia turns with the femur, so the
  /// foot rises ≈ L_f·sin(lift). Ankle: holds −90° (gain 0). Under the thesis' π knee–ankle
  /// coupling the tibia oscillator reaches its extreme during the lift only at β = 1/2; for ripple
  /// and wave it would fold the ankle in mid-stance. Measured on the plant: an ankle sweeping ±30°
  /// slid the feet 9 cm radially in every stance and bounced the trunk 3 cm; a held ankle does
  /// neither.
  kDefault,
};

/// The step of the kDefault map (ControllerConfig::step).
struct StepShape {
  /// Hip swing at μ = 1 [rad], either side of 0, in (0, 45°]: the stride of ripple and wave
  /// (β ≥ 3/4), which keep four or five feet down.
  double hip_amplitude_rad = 0.75 * robot::kHipRange.max_rad;
  /// The tripod's stride (β = 1/2) [rad], in (0, 45°]. Measured on the plant: at ±34° the tripod
  /// had fewer than three feet loaded at 12% of its ticks, at ±26° (0.45 rad) never on earth. The
  /// cause is dynamic, not static: the CG stays 6.5 cm inside the support triangle even at ±34°
  /// (docs/ARCHITECTURE.md, "Joint mapping"). Between β = 1/2 and 3/4 the stride is interpolated
  /// (a gait change glides β).
  double tripod_hip_amplitude_rad = 0.52;
  /// Knee angle at the top of the lift [rad], in (0, 30°]. The foot rises ≈ L_f·sin of it (2.9 cm
  /// at 14°). Chosen with lift_fraction in the sweep of docs/ARCHITECTURE.md ("Walking"): higher
  /// lifts land harder and the tripods' feet flicker off the ground at the hand-over.
  double knee_lift_rad = 14.0 * robot::kDegToRad;
  /// The knee is up for this fraction of the swing, centred in it, in (0, 1]: both tripods stand
  /// for (1 − λ)/2 of a swing at each hand-over. 0.85 came out best of 0.7-0.85 (same sweep).
  double lift_fraction = 0.85;
  /// Front legs (1, 6) turn back and rear legs (3, 4) forward by this much at the centre of their
  /// stride [rad], in [0, 45°) and with hip_amplitude_rad + splay ≤ 45°: their feet then sweep
  /// closer to body x instead of mostly sideways (a front foot's arc at hip 0 runs at 120° to x).
  double splay_rad = 0.0;
};

/// The hip offset that StepShape::splay_rad gives a leg: −splay for the front legs, +splay for the
/// rear legs, 0 for the middle legs.
constexpr double splay_offset_rad(std::size_t leg, double splay_rad) {
  const bool front = leg == 0 || leg == robot::kNumLegs - 1;
  const bool rear = leg == 2 || leg == 3;
  return front ? -splay_rad : (rear ? splay_rad : 0.0);
}

/// StepShape's stride at duty factor β: the tripod's at β ≤ 1/2, the general one at β ≥ 3/4,
/// linear in between.
template <Scalar T>
constexpr T hip_amplitude_for(T duty_factor, T tripod_amplitude_rad, T amplitude_rad) {
  const T w = clamp((duty_factor - lit<T>(0.5)) * lit<T>(4.0), T{}, lit<T>(1.0));
  return tripod_amplitude_rad + w * (amplitude_rad - tripod_amplitude_rad);
}

/// The table for a mapping at duty factor β in (0, 1) (only kDefault depends on β).
/// `hip_amplitude_rad`, `knee_lift_rad` and `lift_fraction` as in StepShape. Cost: one sin_cos and one division.
template <Scalar T>
constexpr JointMapTable<T> joint_map_table(JointMapping mapping, T duty_factor, T hip_amplitude_rad, T knee_lift_rad,
                                           T lift_fraction) {
  if (mapping == JointMapping::kIdentity) {
    return {{{T{}, lit<T>(1.0)}, {T{}, lit<T>(1.0)}, {T{}, lit<T>(1.0)}}};
  }
  // The oscillator spends the fraction δ/π of its period above x = cos δ (δ/ω_sw before the
  // peak, δ/ω_st after), so δ = π(1 − β)λ lifts the knee for the fraction λ of the swing time.
  const T threshold = math::sin_cos(lit<T>(math::kPi) * lift_fraction * (lit<T>(1.0) - duty_factor)).cos;
  const T knee_gain = (knee_lift_rad - lit<T>(robot::kKneeRange.min_rad)) / (lit<T>(1.0) - threshold);
  return {{{T{}, hip_amplitude_rad},
           {lit<T>(robot::kKneeRange.min_rad) - knee_gain * threshold, knee_gain, false},
           {lit<T>(robot::kAnkleRange.mid_rad()), T{}}}};
}

/// Hip→knee lag θ_h^k [rad, in (0, 2π)] that centres the knee's lift (kDefault) in the hip's swing
/// at duty factor β: 3π/2 for the tripod. With λ the lift fraction, the knee's lift starts at its
/// time phase 1 − λ(1 − β)², and should start at the hip's β + (1 − β)(1 − λ)/2.
constexpr double aligned_theta_hk_rad(double duty_factor, double lift_fraction = StepShape{}.lift_fraction) {
  const double b = duty_factor;
  const double l = lift_fraction;
  double lag = b + (1.0 - b) * (1.0 - l) / 2.0 - (1.0 - l * (1.0 - b) * (1.0 - b));
  lag -= static_cast<double>(static_cast<int>(lag));  // into (−1, 1), then [0, 1)
  if (lag < 0.0) lag += 1.0;
  return math::kTwoPi * lag;
}

}  // namespace boogie::core
