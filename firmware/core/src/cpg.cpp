#include "boogie/core/cpg.hpp"

namespace boogie::core {

namespace {

using robot::Joint;
using robot::joint_index;
using robot::kNumLegs;

/// Shortest signed difference b - a of two cycle fractions, in [-1/2, 1/2).
template <Scalar T>
T cycle_difference(T a, T b) {
  return math::wrap_unit(b - a + lit<T>(0.5)) - lit<T>(0.5);
}

}  // namespace

template <Scalar T>
Cpg<T>::Cpg(const CpgConfig& config, double dt_s, Gait gait)
    : config_(config),
      alpha_dt_(from_double<T>(config.alpha_per_s * dt_s)),
      swing_step_rad_(from_double<T>(config.omega_swing_rad_s * dt_s)),
      sqrt_sharpness_(from_double<T>(boogie::sqrt(config.switch_sharpness))),
      saturation_s_(from_double<T>(15.9 / (config.switch_sharpness > 1.0 ? config.switch_sharpness : 1.0))),
      // (1.0001 × the saturation)², at most 15.99, which Q4.27 holds: no s² reaches that anyway
      // (y² <= r² on the unit circle, y² <= mu_max² < 12.3 off it).
      steady_s2_(from_double<T>([&] {
        const double s = 1.0001 * 15.9 / (config.switch_sharpness > 1.0 ? config.switch_sharpness : 1.0);
        return s * s < 15.99 ? s * s : 15.99;
      }())),
      k_body_dt_(from_double<T>(config.body_coupling_per_s * dt_s)),
      k_limb_dt_(from_double<T>(config.limb_coupling_per_s * dt_s)),
      transition_step_(from_double<T>(config.gait_transition_s > dt_s ? dt_s / config.gait_transition_s : 1.0)),
      patterns_{to_pattern(Gait::kTripod), to_pattern(Gait::kRipple), to_pattern(Gait::kWave)},
      target_gait_(gait),
      from_(patterns_[static_cast<std::size_t>(gait)]),
      to_(from_),
      pattern_(from_),
      transition_progress_(lit<T>(1.0)) {
  reset_to_pattern(lit<T>(1.0), {});
}

template <Scalar T>
typename Cpg<T>::Pattern Cpg<T>::to_pattern(Gait gait) {
  const GaitPattern g = gait_pattern(gait);
  Pattern p{from_double<T>(g.duty_factor), {}};
  for (std::size_t leg = 0; leg < kNumLegs; ++leg) p.offset_cycles[leg] = from_double<T>(g.touchdown_offset_cycles[leg]);
  return p;
}

template <Scalar T>
void Cpg<T>::reset_to_pattern(T mu, const std::array<T, kNumLegs>& theta_hk_rad) {
  const auto map = TimePhaseMap<T>::make(pattern_.beta);
  const auto place = [&](std::size_t index, T cycles) {
    const auto sc = math::sin_cos(map.angle_rad(math::wrap_unit(cycles)));
    osc_[index] = {mu * sc.cos, mu * sc.sin};
  };
  for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
    const T hip = -pattern_.offset_cycles[leg];
    const T knee = hip - theta_hk_rad[leg] * lit<T>(1.0 / math::kTwoPi);
    place(joint_index(leg, Joint::kHip), hip);
    place(joint_index(leg, Joint::kKnee), knee);
    place(joint_index(leg, Joint::kAnkle), knee - lit<T>(0.5));
  }
  refresh_caches(CpgInput<T>{mu, theta_hk_rad});  // so that the first step costs what any other does
}

template <Scalar T>
void Cpg<T>::set_gait(Gait gait) {
  if (gait == target_gait_ && !in_transition()) return;
  target_gait_ = gait;
  from_ = pattern_;
  to_ = patterns_[static_cast<std::size_t>(gait)];
  transition_progress_ = T{};
}

template <Scalar T>
void Cpg<T>::set_gait_immediately(Gait gait) {
  target_gait_ = gait;
  from_ = to_ = pattern_ = patterns_[static_cast<std::size_t>(gait)];
  transition_progress_ = lit<T>(1.0);
  ++pattern_version_;
}

template <Scalar T>
void Cpg<T>::advance_transition() {
  if (!in_transition()) return;
  transition_progress_ = min(lit<T>(1.0), transition_progress_ + transition_step_);
  ++pattern_version_;
  const T s = transition_progress_;
  pattern_.beta = from_.beta + (to_.beta - from_.beta) * s;
  // Lags glide along the shorter way round the cycle.
  for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
    const T d = cycle_difference(from_.offset_cycles[leg], to_.offset_cycles[leg]);
    pattern_.offset_cycles[leg] = math::wrap_unit(from_.offset_cycles[leg] + d * s);
  }
}

template <Scalar T>
void Cpg<T>::step(const CpgInput<T>& input) {
  begin_step(input);
  advance(0, kNumOscillators, input);
}

template <Scalar T>
void Cpg<T>::begin_step(const CpgInput<T>& input) {
  advance_transition();
  couple(input);
}

template <Scalar T>
void Cpg<T>::couple(const CpgInput<T>& input) {
  refresh_caches(input);
  // At β = 1/2 the time phase is the angle over 2π, so the time-phase target is the partner's
  // state turned back by the lag: a cached rotation, no atan2 and no sin_cos.
  const bool half_duty = pattern_.beta == lit<T>(0.5);
  const bool general_time_phase = config_.coupling == Coupling::kTimePhase && !half_duty;

  // Written before they are read, and only where they are used: not cleared first.
  std::array<T, kNumOscillators> angle_rad;
  std::array<T, kNumOscillators> radius;
  if (!half_duty || config_.coupling == Coupling::kThesis) {
    for (std::size_t i = 0; i < kNumOscillators; ++i) {
      radius[i] = sqrt(osc_[i].x * osc_[i].x + osc_[i].y * osc_[i].y);
      if (general_time_phase) angle_rad[i] = math::wrap_two_pi(math::atan2(osc_[i].y, osc_[i].x));
    }
  }

  std::array<HopfState<T>, kNumOscillators>& f = coupling_;  // increments over this step
  f = {};
  if (config_.coupling == Coupling::kThesis) {
    couple_thesis(radius, input, f);
  } else if (half_duty) {
    for_each_pull(input, [&](std::size_t p, std::size_t i, std::size_t j, T, T k_dt, bool) {
      const math::SinCos<T>& r = rotations_[p].rot;
      f[i].x += k_dt * ((r.cos * osc_[j].x - r.sin * osc_[j].y) - osc_[i].x);
      f[i].y += k_dt * ((r.sin * osc_[j].x + r.cos * osc_[j].y) - osc_[i].y);
    });
  } else {
    couple_time_phase(angle_rad, radius, input, f);
  }
}

template <Scalar T>
void Cpg<T>::advance(std::size_t first, std::size_t count, const CpgInput<T>& input) {
  const T mu2 = input.mu * input.mu;
  constexpr T kMinRadius = lit<T>(1e-3);
  // Outside the switch's window (|s| clearly beyond saturation_s_, decided from y² against r² without
  // a root or a division) σ is exactly 0 or 1: the step and its rotation are the cached steady ones,
  // the same numbers the full path gives there. On the unit circle only where r > 2e-3, so that
  // s = y/r there.
  constexpr T kSteadyMinR2 = lit<T>(4e-6);
  const std::size_t end = first + count < kNumOscillators ? first + count : kNumOscillators;
  for (std::size_t i = first; i < end; ++i) {
    const HopfState<T> o = osc_[i];
    const T y2 = o.y * o.y;
    const T r2 = o.x * o.x + y2;
    const bool steady = config_.switch_on_unit_circle ? (kSteadyMinR2 < r2 && steady_s2_ * r2 < y2) : steady_s2_ < y2;
    if (steady) {
      osc_[i] = hopf_step(o, steady_rotation_[o.y > T{} ? 1 : 0], mu2, alpha_dt_, coupling_[i]);
      continue;
    }
    const T s = config_.switch_on_unit_circle ? o.y / max(sqrt(r2), kMinRadius) : o.y;
    const T step_rad = switched_step_rad(s, sqrt_sharpness_, saturation_s_, stance_step_rad_, swing_step_rad_);
    osc_[i] = hopf_step(o, step_rad, mu2, alpha_dt_, coupling_[i]);
  }
}

template <Scalar T>
void Cpg<T>::refresh_caches(const CpgInput<T>& input) {
  const auto set = [&](std::size_t p, std::size_t, std::size_t, T lag_cycles, T, bool) {
    rotations_[p] = {lag_cycles, math::sin_cos(-lag_cycles * lit<T>(math::kTwoPi))};
  };
  if (!caches_ready_ || caches_pattern_ != pattern_version_) {
    for_each_body_pull(set);
    // ω_st = (1 − β)/β · ω_sw (eq. 3.8).
    stance_step_rad_ = (lit<T>(1.0) - pattern_.beta) / pattern_.beta * swing_step_rad_;
    for (std::size_t k = 0; k < 2; ++k) {
      steady_rotation_[k] = math::sin_cos_small(blended_step_rad(k == 0 ? T{} : lit<T>(1.0), stance_step_rad_, swing_step_rad_));
    }
  }
  // A new θ_h^k changes two of a leg's four lags (the other two are half a period).
  const auto update = [&](std::size_t p, std::size_t i, std::size_t j, T lag_cycles, T k_dt, bool e) {
    if (!caches_ready_ || !(rotations_[p].lag_cycles == lag_cycles)) set(p, i, j, lag_cycles, k_dt, e);
  };
  for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
    const T knee_lag = input.theta_hk_rad[leg] * lit<T>(1.0 / math::kTwoPi);
    if (!caches_ready_ || !(rotations_[kNumBodyPulls + 4 * leg].lag_cycles == knee_lag)) for_each_limb_pull(leg, input, update);
  }
  caches_pattern_ = pattern_version_;
  caches_ready_ = true;
}

template <Scalar T>
template <class Pull>
void Cpg<T>::for_each_pull(const CpgInput<T>& input, Pull&& pull) const {
  for_each_body_pull(pull);
  for (std::size_t leg = 0; leg < kNumLegs; ++leg) for_each_limb_pull(leg, input, pull);
}

template <Scalar T>
template <class Pull>
void Cpg<T>::for_each_body_pull(Pull&& pull) const {
  for (std::size_t e = 0; e < kNumBodyEdges; ++e) {
    const BodyEdge edge = kBodyEdges[e];
    const std::size_t a = joint_index(edge.from, Joint::kHip);
    const std::size_t b = joint_index(edge.to, Joint::kHip);
    const T lag_b = pattern_.offset_cycles[edge.to] - pattern_.offset_cycles[edge.from];  // b lags a
    pull(2 * e, b, a, lag_b, k_body_dt_, e == kEdge45);
    pull(2 * e + 1, a, b, -lag_b, k_body_dt_, e == kEdge45);
  }
}

template <Scalar T>
template <class Pull>
void Cpg<T>::for_each_limb_pull(std::size_t leg, const CpgInput<T>& input, Pull&& pull) const {
  const std::size_t hip = joint_index(leg, Joint::kHip);
  const std::size_t knee = joint_index(leg, Joint::kKnee);
  const std::size_t ankle = joint_index(leg, Joint::kAnkle);
  const T knee_lag = input.theta_hk_rad[leg] * lit<T>(1.0 / math::kTwoPi);
  const std::size_t p = kNumBodyPulls + 4 * leg;  // the first pull is the knee's from the hip (refresh_rotations)
  pull(p, knee, hip, knee_lag, k_limb_dt_, false);
  pull(p + 1, ankle, hip, knee_lag + lit<T>(0.5), k_limb_dt_, false);
  pull(p + 2, ankle, knee, lit<T>(0.5), k_limb_dt_, false);
  pull(p + 3, knee, ankle, lit<T>(0.5), k_limb_dt_, false);
}

template <Scalar T>
void Cpg<T>::couple_time_phase(const std::array<T, kNumOscillators>& angle_rad,
                               const std::array<T, kNumOscillators>& radius, const CpgInput<T>& input,
                               std::array<HopfState<T>, kNumOscillators>& f) const {
  const auto map = TimePhaseMap<T>::make(pattern_.beta);
  std::array<T, kNumOscillators> cycles{};
  for (std::size_t i = 0; i < kNumOscillators; ++i) cycles[i] = map.cycles(angle_rad[i]);
  // Partner j moved to where i should be: j's time phase minus the lag, at j's radius.
  for_each_pull(input, [&](std::size_t, std::size_t i, std::size_t j, T lag_cycles, T k_dt, bool) {
    const auto sc = math::sin_cos(map.angle_rad(math::wrap_unit(cycles[j] - lag_cycles)));
    f[i].x += k_dt * (radius[j] * sc.cos - osc_[i].x);
    f[i].y += k_dt * (radius[j] * sc.sin - osc_[i].y);
  });
}

template <Scalar T>
void Cpg<T>::couple_thesis(const std::array<T, kNumOscillators>& radius, const CpgInput<T>& input,
                           std::array<HopfState<T>, kNumOscillators>& f) const {
  constexpr T kMinRadius = lit<T>(1e-6);
  // Term of eq. 3.9 from partner j on i: k·R(θ_j^i)·[0, (x_j + y_j)/r_j]ᵀ = k·v·(−sin θ, cos θ),
  // with θ_j^i = −2π·lag: table 3.1's θ_from^to is 2π(ψ_from − ψ_to) (the printed θ_4^5 flips,
  // which turns the sine's sign).
  for_each_pull(input, [&](std::size_t p, std::size_t i, std::size_t j, T, T k_dt, bool is_edge45) {
    const T v = (osc_[j].x + osc_[j].y) / max(radius[j], kMinRadius);
    const math::SinCos<T>& r = rotations_[p].rot;
    const T sin = is_edge45 && config_.theta45_as_printed ? -r.sin : r.sin;
    f[i].x -= k_dt * v * sin;
    f[i].y += k_dt * v * r.cos;
  });
}

template class Cpg<float>;
template class Cpg<Q4_27>;
template class Cpg<double>;

}  // namespace boogie::core
