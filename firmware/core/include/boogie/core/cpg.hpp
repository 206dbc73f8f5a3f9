// The two-layer CPG (thesis 3.3): a body layer of six coxa oscillators coupled on seven edges
// (fig. 3.9), and per leg a limb layer of femur and tibia oscillators driven one way by the
// leg's coxa oscillator (eq. 3.10, fig. 3.14).
//
// No heap, no I/O. step() costs a bounded amount of work: 18 square roots, 18 divisions and 18
// switches, plus, at a duty factor of 1/2 (the tripod), one rotation by a cached matrix per
// coupling; at any other duty factor 18 atan2 and 38 sin_cos more. A coupling's rotation is
// recomputed (one sin_cos) only on the ticks its lag changes: a new θ_h^k, a gait transition.
// T is the CPG's number type: float, or Q4.27 under a Q7.24 controller (see cpg_number_t).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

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

/// What the command sets (motion.hpp): each leg's stride and the feet's lift, read by the joint
/// map only (Controller), not by the oscillators.
template <Scalar T>
struct GaitShape {
  /// Each hip's swing as a multiple of the gait's (±2 at most); negative: the leg walks backwards.
  std::array<T, robot::kNumLegs> stride{lit<T>(1.0), lit<T>(1.0), lit<T>(1.0), lit<T>(1.0), lit<T>(1.0), lit<T>(1.0)};
  T lift{lit<T>(1.0)};  ///< the knees' lift as a fraction of the gait's, in [0, 1]: 0 keeps every foot down
};

template <Scalar T>
class Cpg {
 public:
  static constexpr std::size_t kNumOscillators = robot::kNumJoints;
  /// Directed couplings: both ways along each body edge, four in each limb layer.
  static constexpr std::size_t kNumBodyPulls = 2 * kNumBodyEdges;
  static constexpr std::size_t kNumPulls = kNumBodyPulls + 4 * robot::kNumLegs;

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

  /// step() in parts, so that its work can be spread over control ticks: begin_step() applies a
  /// gait transition's glide and makes the couplings from the current states (couple() only the
  /// latter), then advance() moves oscillators [first, first + count) by the step; the step is
  /// whole once every oscillator has advanced exactly once. step() is begin_step() then
  /// advance(0, 18).
  void begin_step(const CpgInput<T>& input);
  void couple(const CpgInput<T>& input);
  void advance(std::size_t first, std::size_t count, const CpgInput<T>& input);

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
  /// Calls pull(p, receiver, sender, lag_cycles, k_dt, is_edge45) for each of the kNumPulls
  /// directed couplings p: 14 in the body layer, 4 per limb layer. `lag_cycles`: how far the
  /// receiver should lag the sender, in periods.
  template <class Pull>
  void for_each_pull(const CpgInput<T>& input, Pull&& pull) const;
  /// The body layer's pulls (0 .. kNumBodyPulls − 1), and leg `leg`'s limb-layer pulls.
  template <class Pull>
  void for_each_body_pull(Pull&& pull) const;
  template <class Pull>
  void for_each_limb_pull(std::size_t leg, const CpgInput<T>& input, Pull&& pull) const;
  /// Brings rotations_ up to date with the lags of `input` and of the pattern in force (the body
  /// layer's when the pattern changed, a leg's when its θ_h^k did), and the steady steps with β.
  void refresh_caches(const CpgInput<T>& input);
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
  T steady_s2_;        ///< (1.0001·saturation_s_)²: s² beyond it is clearly outside the switch's window
  T k_body_dt_;        ///< k·dt of the body layer
  T k_limb_dt_;        ///< k·dt of the limb layers
  T transition_step_;  ///< fraction of a transition done per step

  std::array<Pattern, kAllGaits.size()> patterns_;  ///< every gait, converted once, by Gait value
  Gait target_gait_;
  Pattern from_;       ///< pattern at the start of the current transition
  Pattern to_;         ///< target pattern
  Pattern pattern_;    ///< pattern in force
  T transition_progress_;  ///< progress of the current transition in [0, 1]; 1 when none

  /// A coupling's lag and R(−2π·lag) as (sin, cos): the sender's state turned back by the lag.
  struct PullRotation {
    T lag_cycles;
    math::SinCos<T> rot;
  };
  std::array<PullRotation, kNumPulls> rotations_{};
  T stance_step_rad_{};  ///< ω_st·dt at the β in force
  /// The rotation by the phase advance outside the switch's window: [0] swing (σ = 0), [1] stance (σ = 1).
  std::array<math::SinCos<T>, 2> steady_rotation_{};
  bool caches_ready_ = false;
  std::uint32_t pattern_version_ = 0;  ///< counts the changes of pattern_
  std::uint32_t caches_pattern_ = 0;   ///< the pattern_version_ the caches were made for

  std::array<HopfState<T>, kNumOscillators> osc_{};
  std::array<HopfState<T>, kNumOscillators> coupling_{};  ///< of the step begun: dt·f per oscillator
};

extern template class Cpg<float>;
extern template class Cpg<Q4_27>;
extern template class Cpg<double>;

}  // namespace boogie::core
