// Joint PD control with the servo torque limit (thesis 5.2.1, table 5.2).
//
// Sign convention. The thesis' Simulink PD (fig. 5.5) feeds the error measured − reference and
// so prints negative gains (Kp = −5, Kd = −3 on the hip). Here the error is reference − measured
// and the gains are positive, which is the same law:
//     τ = Kp·(q_ref − q) + Kd·(q̇_ref − q̇),  then saturated to ±10 N·m.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "boogie/common/robot.hpp"
#include "boogie/common/scalar.hpp"

namespace boogie::core {

struct PdGains {
  double kp_Nm_per_rad;
  double kd_Nms_per_rad;
};

/// Table 5.2 with the sign converted: hip, knee, ankle.
inline constexpr std::array<PdGains, robot::kJointsPerLeg> kThesisPdGains{{{5.0, 3.0}, {5.0, 4.0}, {4.0, 2.0}}};

/// The project's default gains. Measured on the plant (docs/ARCHITECTURE.md, "Walking"): with the
/// thesis' Kp = 4-5 N·m/rad a stance leg sags 8 mm under a third of the robot, the contact duty
/// factors miss β by up to 0.4 and the validation gait's CG drops 11 mm; with Kp = 80, Kd = 2.5
/// every gait's duty factors are within 0.05 of β (with the default step) and the CG stays within 4 mm. Kd·h/I = 0.48
/// with the servo's reflected inertia (< 1: no sign flip per tick).
inline constexpr std::array<PdGains, robot::kJointsPerLeg> kDefaultPdGains{{{80.0, 2.5}, {80.0, 2.5}, {80.0, 2.5}}};

/// The safe output: a joint whose inputs are not all finite gets 0 N·m (the servo goes limp rather
/// than being driven by garbage) and `*fault` is set. Finite inputs of any size give a command
/// in [−10, 10] N·m; in Fixed, out-of-range products saturate and the clamp still holds.
template <Scalar T>
constexpr T pd_torque_Nm(T kp, T kd, T q_ref_rad, T q_rad, T qd_ref_rad_s, T qd_rad_s, bool* fault) {
  constexpr T kLimit = lit<T>(robot::kServoTorqueLimit_Nm);
  if constexpr (std::is_floating_point_v<T>) {
    // The common case in one comparison: a torque within the limit. It is the one the full
    // path below gives (scaling by 1/16 and 16 is exact in binary floating point, short of
    // subnormal products), and it cannot come from a non-finite input (any makes the torque NaN
    // or infinite).
    const T tau = kp * (q_ref_rad - q_rad) + kd * (qd_ref_rad_s - qd_rad_s);
    if (abs(tau) <= kLimit) return tau;
  }
  if (!(is_finite(q_ref_rad) && is_finite(q_rad) && is_finite(qd_ref_rad_s) && is_finite(qd_rad_s))) {
    *fault = true;
    return T{};
  }
  // Formed as τ/16 so that in Q7.24 neither term saturates below 2048 N·m: two terms of opposite
  // sign that each saturated at 128 could otherwise sum to the wrong sign. Exact in float.
  constexpr T kSixteenth = lit<T>(1.0 / 16.0);
  const T tau_16 = (kp * kSixteenth) * (q_ref_rad - q_rad) + (kd * kSixteenth) * (qd_ref_rad_s - qd_rad_s);
  if (!(tau_16 == tau_16)) {  // float: huge errors of opposite sign, inf − inf
    *fault = true;
    return T{};
  }
  constexpr T kLimit16 = lit<T>(robot::kServoTorqueLimit_Nm / 16.0);
  const T clamped = clamp(tau_16, -kLimit16, kLimit16);
  // ×16 is exact; at the limit it gives exactly ±kLimit.
  return clamped == kLimit16 ? kLimit : (clamped == -kLimit16 ? -kLimit : clamped * from_int<T>(16));
}

/// Gains per joint type (hip, knee, ankle) in the number type, converted once at set-up.
template <Scalar T>
struct PdTable {
  std::array<T, robot::kJointsPerLeg> kp{};
  std::array<T, robot::kJointsPerLeg> kd{};

  static constexpr PdTable from(const std::array<PdGains, robot::kJointsPerLeg>& gains) {
    PdTable t;
    for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) {
      t.kp[j] = from_double<T>(gains[j].kp_Nm_per_rad);
      t.kd[j] = from_double<T>(gains[j].kd_Nms_per_rad);
    }
    return t;
  }
};

/// PD on all 18 joints. Returns how many joints got the safe output because an input was not finite.
template <Scalar T>
constexpr std::uint32_t pd_all_joints(const PdTable<T>& gains, const std::array<T, robot::kNumJoints>& q_ref_rad,
                                      const std::array<T, robot::kNumJoints>& qd_ref_rad_s,
                                      const std::array<T, robot::kNumJoints>& q_rad, const std::array<T, robot::kNumJoints>& qd_rad_s,
                                      std::array<T, robot::kNumJoints>& tau_Nm) {
  std::uint32_t faults = 0;
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
    const std::size_t j = i % robot::kJointsPerLeg;
    bool fault = false;
    tau_Nm[i] = pd_torque_Nm(gains.kp[j], gains.kd[j], q_ref_rad[i], q_rad[i], qd_ref_rad_s[i], qd_rad_s[i], &fault);
    faults += fault ? 1U : 0U;
  }
  return faults;
}

}  // namespace boogie::core
