// From oscillator outputs to joint targets: a per-joint affine map clamped to the joint range.
#pragma once

#include <array>
#include <cstdint>

#include "boogie/common/math.hpp"
#include "boogie/common/robot.hpp"
#include "boogie/common/scalar.hpp"

namespace boogie::core {

/// q_ref = clamp(offset + gain·x, joint range); q̇_ref = gain·ẋ inside the range, 0 when clamped.
template <Scalar T>
struct JointMap {
  T offset_rad;
  T gain_rad;  ///< [rad per unit of oscillator output]
};

/// Hip, knee, ankle; the same for every leg.
template <Scalar T>
using JointMapTable = std::array<JointMap<T>, robot::kJointsPerLeg>;

enum class JointMapping : std::uint8_t {
  /// Thesis: x is the angle in rad (offset 0, gain 1), still clamped to the range. With μ = 1
  /// the hip overshoots its ±45° and the ankle sits on its −60° stop; kept for comparison.
  kIdentity,
  /// Default: the limit cycle of amplitude 1 fills each joint's range so feet lift in swing and
  /// push in stance. Hip: ±34° stride. Knee: lifts from its 0° stop only while its oscillator
  /// is in the top (1 − β) of its cycle, so the foot is up for as long as the swing lasts.
  /// Ankle: folds to −120° at the top of the lift, opens towards −60° in mid-stance.
  kDefault,
};

/// The table for a mapping at duty factor β in (0, 1) (only kDefault depends on β).
/// Cost: one sin_cos and one division.
template <Scalar T>
constexpr JointMapTable<T> joint_map_table(JointMapping mapping, T duty_factor) {
  if (mapping == JointMapping::kIdentity) {
    return {{{T{}, lit<T>(1.0)}, {T{}, lit<T>(1.0)}, {T{}, lit<T>(1.0)}}};
  }
  // The oscillator spends the fraction δ/π of its period above x = cos δ (δ/ω_sw before the
  // peak, δ/ω_st after), so δ = π(1 − β) lifts the knee for exactly the swing time.
  const T threshold = math::sin_cos(lit<T>(math::kPi) * (lit<T>(1.0) - duty_factor)).cos;
  const T knee_gain = lit<T>(robot::kKneeRange.span_rad()) / (lit<T>(1.0) - threshold);
  return {{{T{}, lit<T>(0.75 * robot::kHipRange.max_rad)},
           {lit<T>(robot::kKneeRange.min_rad) - knee_gain * threshold, knee_gain},
           {lit<T>(robot::kAnkleRange.mid_rad()), lit<T>(0.5 * robot::kAnkleRange.span_rad())}}};
}

/// Hip→knee lag θ_h^k [rad, in (0, 2π)] that puts the knee's lift (kDefault) exactly over the
/// hip's swing at duty factor β: 3π/2 for the tripod. Under kDefault the knee's lift starts at
/// its time phase β(2 − β) and the hip's swing at β, so the knee lags by −β(1 − β) of a period.
constexpr double aligned_theta_hk_rad(double duty_factor) {
  return math::kTwoPi * (1.0 - duty_factor * (1.0 - duty_factor));
}

}  // namespace boogie::core
