// One Hopf oscillator (thesis eq. 3.6) with separate swing and stance frequencies (eqs. 3.7-3.8),
// and the fixed-step integrator the CPG uses.
#pragma once

#include "boogie/common/math.hpp"
#include "boogie/common/scalar.hpp"

namespace boogie::core {

/// Oscillator state. x is the output; (x, y) turns counter-clockwise, so x descends (stance)
/// while y > 0 and ascends (swing) while y < 0 (thesis fig. 3.6).
template <Scalar T>
struct HopfState {
  T x{};
  T y{};
};

/// ω_sw·dt + (ω_st − ω_sw)·dt·σ for a switch value σ in [0, 1]: σ = 1 gives the stance step, 0 the
/// swing step (exactly what switched_step_rad gives where the switch saturates).
template <Scalar T>
constexpr T blended_step_rad(T sigma, T stance_step_rad, T swing_step_rad) {
  return swing_step_rad + (stance_step_rad - swing_step_rad) * sigma;
}

/// Phase advance per step [rad] of eq. 3.7: ω_st·dt while y > 0 (stance), ω_sw·dt while y < 0
/// (swing), switched by a logistic of sharpness a: ω = ω_sw + (ω_st − ω_sw)·σ(a·s), where s is y
/// itself (thesis) or y/r. Everything is per step so that no frequency in rad/s has to fit T.
template <Scalar T>
/// `sqrt_sharpness` is √a and `saturation_s` is 15.9/a (see math::sigmoid_of_product).
constexpr T switched_step_rad(T s, T sqrt_sharpness, T saturation_s, T stance_step_rad, T swing_step_rad) {
  return blended_step_rad(math::sigmoid_of_product(sqrt_sharpness, s, saturation_s), stance_step_rad, swing_step_rad);
}

/// Advances one oscillator by one step under eq. 3.6, plus the coupling's increment over the step
/// (`coupling` = dt·f, already integrated).
///
/// Split step, stable for any α·μ²·dt (α = 300, μ = π, dt = 1 ms gives α·μ²·dt ≈ 3, where explicit
/// Euler diverges):
///  1. rotate by ω·dt exactly (the oscillator's phase advance);
///  2. radial part ṙ = α(μ² − r²)r, linearly implicit in r²: r ← r·(1 + hμ²)/(1 + hr²), h = α·dt.
///     Its fixed point is r = μ and its growth factor there is (1 − hμ²)/(1 + hμ²), in (−1, 1);
///  3. add the coupling increment.
/// `rot` is the sin and cos of the step's phase advance ω·dt. Cost: one division.
template <Scalar T>
constexpr HopfState<T> hopf_step(HopfState<T> s, const math::SinCos<T>& rot, T mu_squared, T alpha_dt, HopfState<T> coupling) {
  const T xr = rot.cos * s.x - rot.sin * s.y;
  const T yr = rot.sin * s.x + rot.cos * s.y;
  const T r2 = xr * xr + yr * yr;
  const T g = (lit<T>(1.0) + alpha_dt * mu_squared) / (lit<T>(1.0) + alpha_dt * r2);
  return {g * xr + coupling.x, g * yr + coupling.y};
}

/// The same for a phase advance `step_rad` (one small-angle sin_cos more).
template <Scalar T>
constexpr HopfState<T> hopf_step(HopfState<T> s, T step_rad, T mu_squared, T alpha_dt, HopfState<T> coupling) {
  return hopf_step(s, math::sin_cos_small(step_rad), mu_squared, alpha_dt, coupling);
}

/// Time phase: the fraction of the period elapsed since stance onset (x at its maximum, angle 0),
/// for duty factor β, treating the frequency switch as sharp. The angle φ = atan2(y, x) is in
/// [0, 2π): stance covers φ in [0, π) and the time fraction [0, β); swing covers the rest.
/// For β ≠ 1/2 this differs from φ/2π; in time phase the intended gait is exact.
template <Scalar T>
struct TimePhaseMap {
  T beta;          ///< duty factor
  T inv_beta;      ///< 1/β
  T inv_swing;     ///< 1/(1 − β)

  static constexpr TimePhaseMap make(T duty_factor) {
    return {duty_factor, lit<T>(1.0) / duty_factor, lit<T>(1.0) / (lit<T>(1.0) - duty_factor)};
  }
  /// φ in [0, 2π) -> time phase in [0, 1).
  constexpr T cycles(T angle_rad) const {
    const T half_turns = angle_rad * lit<T>(1.0 / math::kPi);  // in [0, 2)
    if (half_turns < lit<T>(1.0)) return beta * half_turns;
    return beta + (lit<T>(1.0) - beta) * (half_turns - lit<T>(1.0));
  }
  /// Time phase in [0, 1) -> φ in [0, 2π).
  constexpr T angle_rad(T cycles_) const {
    if (cycles_ < beta) return lit<T>(math::kPi) * cycles_ * inv_beta;
    return lit<T>(math::kPi) + lit<T>(math::kPi) * (cycles_ - beta) * inv_swing;
  }
};

}  // namespace boogie::core
