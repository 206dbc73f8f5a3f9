// The thesis' validation gait (section 5.3): a scripted tripod used to check the physical model
// before any CPG or policy. Legs 1, 3, 5: hip = π/4·sin(πt), knee = π/3·cos(πt) where that is
// positive (else 0), ankle from the IK that keeps the hips at the initial height; legs 2, 4, 6
// the same one second later. Targets are clamped to the joint ranges (the printed knee reaches
// 60°, past its 30° stop). The same PD as the CPG controller closes the loop.
#pragma once

#include <array>

#include "boogie/common/kinematics.hpp"
#include "boogie/core/controller.hpp"

namespace boogie::core {

template <Scalar T>
class ValidationGait {
 public:
  /// `hip_height_m`: the height of the hips above the ground that the ankle IK holds.
  ValidationGait(const ControllerConfig& config, double hip_height_m)
      : dt_s_(from_double<T>(1.0 / config.rate_hz)),
        drop_m_(from_double<T>(hip_height_m)),
        pd_(PdTable<T>::from(config.pd)) {
    targets(T{}, out_.q_ref_rad);
  }

  /// Targets at time t_s (no rate limit; the first tick's velocity target is 0).
  void targets(T t_s, std::array<T, robot::kNumJoints>& q) const {
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const T t = leg % 2 == 0 ? t_s : t_s + lit<T>(1.0);  // legs 2, 4, 6 one second later
      const auto sc = math::sin_cos(lit<T>(math::kPi) * t);
      const T hip = lit<T>(math::kPi / 4) * sc.sin;
      const T knee_raw = sc.cos < T{} ? T{} : lit<T>(math::kPi / 3) * sc.cos;
      const T knee = clamp(knee_raw, lit<T>(robot::kKneeRange.min_rad), lit<T>(robot::kKneeRange.max_rad));
      q[leg * 3 + 0] = clamp(hip, lit<T>(robot::kHipRange.min_rad), lit<T>(robot::kHipRange.max_rad));
      q[leg * 3 + 1] = knee;
      q[leg * 3 + 2] = kinematics::ankle_for_drop(knee, drop_m_);
    }
  }

  const TickOutput<T>& tick(const JointSensors<T>& sensors) {
    const auto previous = out_.q_ref_rad;
    t_s_ = t_s_ + dt_s_;
    targets(t_s_, out_.q_ref_rad);
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) out_.qd_ref_rad_s[i] = (out_.q_ref_rad[i] - previous[i]) / dt_s_;
    non_finite_sensor_ += pd_all_joints(pd_, out_.q_ref_rad, out_.qd_ref_rad_s, sensors.q_rad, sensors.qd_rad_s, out_.tau_Nm);
    return out_;
  }

  const TickOutput<T>& output() const { return out_; }
  /// Joint ticks commanded the safe 0 N·m for a non-finite input (as ControllerCounters).
  std::uint32_t non_finite_sensor() const { return non_finite_sensor_; }

 private:
  T dt_s_;
  T drop_m_;
  T t_s_{};
  PdTable<T> pd_;
  TickOutput<T> out_{};
  std::uint32_t non_finite_sensor_ = 0;
};

}  // namespace boogie::core
