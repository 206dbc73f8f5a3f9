// The two-layer CPG (thesis 3.3): a body layer of six coxa oscillators coupled on seven edges
// (fig. 3.9), and per leg a limb layer of femur and tibia oscillators driven one way by the
// leg's coxa oscillator (eq. 3.10, fig. 3.14).
//
// No heap, no I/O. step() costs a fixed amount of work: 18 atan2, 56 sin_cos, 40 divisions.
// T is the CPG's number type: float, or Q4.27 under a Q7.24 controller (see cpg_number_t).
#pragma once

#include <array>
#include <cstddef>

#include "boogie/common/robot.hpp"
#include "boogie/common/scalar.hpp"
#include "boogie/core/cpg_config.hpp"
#include "boogie/core/gait.hpp"
#include "boogie/core/hopf.hpp"

namespace boogie::core {

/// What the policy sets (thesis 3.3.1): the common amplitude μ and each leg's hip→knee lag.
template <Scalar T>
struct CpgInput {
  T mu{lit<T>(1.0)};                               ///< amplitude of every oscillator, >= 0
  std::array<T, robot::kNumLegs> theta_hk_rad{};   ///< knee lags hip by this much of a period ·2π
};

template <Scalar T>
class Cpg {
 public:
  static constexpr std::size_t kNumOscillators = robot::kNumJoints;

  /// `dt_s` is the step of every step() call. `config` must have passed validate().
  Cpg(const CpgConfig& config, double dt_s, Gait gait);

  /// Puts the network on the intended pattern of the current gait at amplitude mu, hips at the
  /// start of leg 1's stance, femur and tibia at their lags (thesis 3.3.2 starts this way).
  void reset_to_pattern(T mu, const std::array<T, robot::kNumLegs>& theta_hk_rad);

  /// Selects a gait. β and the lags glide there over config.gait_transition_s; 0 jumps at once.
  void set_gait(Gait gait);
  /// Selects a gait with no glide (for setting up a state).
  void set_gait_immediately(Gait gait);

  void step(const CpgInput<T>& input);

  const std::array<HopfState<T>, kNumOscillators>& states() const { return osc_; }
  void set_state(std::size_t joint_index, HopfState<T> s) { osc_[joint_index] = s; }

  Gait gait() const { return target_gait_; }
  bool in_transition() const { return transition_progress_ < lit<T>(1.0); }
  /// The duty factor currently in force (moves during a gait transition).
  T duty_factor() const { return pattern_.beta; }

 private:
  struct Pattern {
    T beta;
    std::array<T, robot::kNumLegs> offset_cycles;
  };
  static Pattern to_pattern(Gait gait);
  void advance_transition();
  /// Calls pull(receiver, sender, lag_cycles, k_dt, is_edge45) for each of the 38 directed
  /// couplings: 14 in the body layer, 4 per limb layer. `lag_cycles`: how far the receiver
  /// should lag the sender, in periods.
  template <class Pull>
  void for_each_pull(const CpgInput<T>& input, Pull&& pull) const;
  void couple_time_phase(const std::array<T, kNumOscillators>& angle_rad,
                         const std::array<T, kNumOscillators>& radius, const CpgInput<T>& input,
                         std::array<HopfState<T>, kNumOscillators>& f) const;
  void couple_thesis(const std::array<T, kNumOscillators>& radius, const CpgInput<T>& input,
                     std::array<HopfState<T>, kNumOscillators>& f) const;

  CpgConfig config_;
  T alpha_dt_;         ///< α·dt
  T swing_step_rad_;   ///< ω_sw·dt
  T sqrt_sharpness_;   ///< √a (a itself may not fit Q4.27)
  T saturation_s_;     ///< |s| beyond which σ(a·s) is 0 or 1
  T k_body_dt_;        ///< k·dt of the body layer
  T k_limb_dt_;        ///< k·dt of the limb layers
  T transition_step_;  ///< fraction of a transition done per step

  std::array<Pattern, kAllGaits.size()> patterns_;  ///< every gait, converted once, by Gait value
  Gait target_gait_;
  Pattern from_;       ///< pattern at the start of the current transition
  Pattern to_;         ///< target pattern
  Pattern pattern_;    ///< pattern in force
  T transition_progress_;  ///< progress of the current transition in [0, 1]; 1 when none

  std::array<HopfState<T>, kNumOscillators> osc_{};
};

extern template class Cpg<float>;
extern template class Cpg<Q4_27>;
extern template class Cpg<double>;

}  // namespace boogie::core
