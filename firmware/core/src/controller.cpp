#include "boogie/core/controller.hpp"

namespace boogie::core {

namespace {

constexpr bool in_range(double v, double lo, double hi) { return v >= lo && v <= hi; }  // false for NaN
constexpr auto kJoints = static_cast<std::uint32_t>(robot::kNumJoints);

}  // namespace

ConfigError validate(const ControllerConfig& c) {
  if (!in_range(c.rate_hz, 100.0, 10000.0)) return ConfigError::kRate;
  if (c.cpg_ticks_per_step < 1 || c.cpg_ticks_per_step > kMaxCpgTicksPerStep) return ConfigError::kCpgTicksPerStep;
  const double cpg_rate_hz = c.rate_hz / c.cpg_ticks_per_step;
  if (!(c.cpg.alpha_per_s > 0.0 && c.cpg.alpha_per_s <= 10000.0)) return ConfigError::kAlpha;
  if (!(c.cpg.omega_swing_rad_s > 0.0 && c.cpg.omega_swing_rad_s <= 100.0)) return ConfigError::kOmega;
  // Per-step angles must stay small enough for one sin_cos and a sampled switch.
  if (c.cpg.omega_swing_rad_s / cpg_rate_hz > 0.2) return ConfigError::kOmega;
  if (!in_range(c.cpg.switch_sharpness, 0.0, 250.0)) return ConfigError::kSharpness;  // √a fits Q4.27
  if (!in_range(c.cpg.body_coupling_per_s, 0.0, 100.0) || !in_range(c.cpg.limb_coupling_per_s, 0.0, 100.0)) {
    return ConfigError::kCoupling;
  }
  if (!in_range(c.cpg.gait_transition_s, 0.0, 60.0)) return ConfigError::kTransition;
  for (const PdGains& g : c.pd) {
    // Gains are Q7.24 constants.
    if (!in_range(g.kp_Nm_per_rad, 0.0, 100.0) || !in_range(g.kd_Nms_per_rad, 0.0, 100.0)) return ConfigError::kGains;
  }
  if (!(c.max_target_rate_rad_s > 0.0 && c.max_target_rate_rad_s <= 1000.0)) return ConfigError::kTargetRate;
  // The Q4.27 CPG state must hold r² = μ² with room to spare.
  if (!(c.mu_max > 0.0 && c.mu_max <= 3.5)) return ConfigError::kMuMax;
  const double widest_stride = c.step.hip_amplitude_rad > c.step.tripod_hip_amplitude_rad ? c.step.hip_amplitude_rad
                                                                                        : c.step.tripod_hip_amplitude_rad;
  if (!(c.step.hip_amplitude_rad > 0.0 && c.step.hip_amplitude_rad <= robot::kHipRange.max_rad) ||
      !(c.step.tripod_hip_amplitude_rad > 0.0 && c.step.tripod_hip_amplitude_rad <= robot::kHipRange.max_rad) ||
      !(c.step.splay_rad >= 0.0 && widest_stride + c.step.splay_rad <= robot::kHipRange.max_rad + 1e-12) ||
      !(c.step.knee_lift_rad > robot::kKneeRange.min_rad && c.step.knee_lift_rad <= robot::kKneeRange.max_rad) ||
      !(c.step.lift_fraction > 0.05 && c.step.lift_fraction <= 1.0)) {
    return ConfigError::kStep;
  }
  const MotionConfig& m = c.motion;
  if (!(m.vx_min_mps <= 0.0 && m.vx_max_mps >= 0.0 && m.vx_max_mps - m.vx_min_mps <= 10.0) || !in_range(m.wz_max_rad_s, 0.0, 10.0) ||
      !(m.accel_mps2 > 0.0 && m.accel_mps2 <= 100.0) || !(m.yaw_accel_rad_s2 > 0.0 && m.yaw_accel_rad_s2 <= 100.0) ||
      !in_range(m.host_timeout_s, 0.01, 10.0) || !in_range(m.still_vx_mps, 0.0, 1.0) || !in_range(m.still_wz_rad_s, 0.0, 1.0) ||
      !in_range(m.gait_fade_s, 0.01, 10.0) || !in_range(m.stand_up_s, 0.01, 60.0) || !in_range(m.sit_down_s, 0.01, 60.0) ||
      !in_range(m.speed_per_stride_mps, 0.01, 10.0) || !in_range(m.yaw_rate_per_stride_rad_s, 0.01, 100.0) ||
      !in_range(m.stride_max, 0.0, 2.0) || !in_range(m.heading_gain_per_s, 0.01, 100.0) || !in_range(m.heading_trim_max_rad_s, 0.0, 10.0) || static_cast<std::uint8_t>(m.start_mode) >= kRobotModeCount ||
      !in_range(m.start_vx_mps, m.vx_min_mps, m.vx_max_mps) || !in_range(m.start_wz_rad_s, -m.wz_max_rad_s, m.wz_max_rad_s)) {
    return ConfigError::kMotion;
  }
  const ReflexConfig& r = c.reflex;
  // The raise may take the lift's top to the knee's stop; 1e-9 rad lets a raise given in degrees
  // reach it after the conversion's rounding (16° = 30° − 14° would otherwise be refused).
  if (!in_range(r.hold_above_rad, 0.0, robot::kKneeRange.max_rad) || !in_range(r.level_gain_per_s, 0.0, 100.0) ||
      !in_range(r.max_knee_rad, 0.0, robot::kKneeRange.max_rad) || !(r.early_above_rad > 0.0 && r.early_above_rad <= robot::kKneeRange.max_rad) ||
      !in_range(r.raise_lift_rad, 0.0, robot::kKneeRange.max_rad - c.step.knee_lift_rad + 1e-9) || !(r.raise_fade_per_s > 0.0 && r.raise_fade_per_s <= 10.0)) {
    return ConfigError::kReflex;
  }
  return ConfigError::kOk;
}

ControllerConfig for_gravity(const ControllerConfig& config, double gravity_mps2) {
  const double s = boogie::sqrt(gravity_mps2 / robot::kEarthGravity_mps2);
  ControllerConfig c = config;
  c.cpg.omega_swing_rad_s *= s;
  c.cpg.alpha_per_s *= s;
  c.cpg.body_coupling_per_s *= s;
  c.cpg.limb_coupling_per_s *= s;
  c.cpg.gait_transition_s /= s;
  c.max_target_rate_rad_s *= s;
  c.reflex.level_gain_per_s *= s;
  c.reflex.raise_fade_per_s *= s;
  for (PdGains& g : c.pd) {
    g.kp_Nm_per_rad *= s * s;
    g.kd_Nms_per_rad *= s;
  }
  MotionConfig& m = c.motion;
  for (double* v : {&m.vx_min_mps, &m.vx_max_mps, &m.wz_max_rad_s, &m.still_vx_mps, &m.still_wz_rad_s, &m.speed_per_stride_mps,
                    &m.yaw_rate_per_stride_rad_s, &m.start_vx_mps, &m.start_wz_rad_s, &m.heading_gain_per_s, &m.heading_trim_max_rad_s}) {
    *v *= s;
  }
  m.accel_mps2 *= s * s;
  m.yaw_accel_rad_s2 *= s * s;
  for (double* t : {&m.gait_fade_s, &m.stand_up_s, &m.sit_down_s}) *t /= s;
  return c;
}

const char* config_error_field(ConfigError error) {
  switch (error) {
    case ConfigError::kOk: return "";
    case ConfigError::kRate: return "rate_hz (100..10000)";
    case ConfigError::kAlpha: return "cpg.alpha_per_s (0..10000]";
    case ConfigError::kOmega: return "cpg.omega_swing_rad_s (0..100]";
    case ConfigError::kSharpness: return "cpg.switch_sharpness (0..250)";
    case ConfigError::kCoupling: return "cpg coupling gains (0..100)";
    case ConfigError::kTransition: return "cpg.gait_transition_s (0..60)";
    case ConfigError::kGains: return "pd gains (0..100)";
    case ConfigError::kTargetRate: return "max_target_rate_rad_s (0..1000]";
    case ConfigError::kMuMax: return "mu_max (0..3.5]";
    case ConfigError::kCpgTicksPerStep: return "cpg_ticks_per_step (1..10)";
    case ConfigError::kMotion:
      return "motion (vx_min <= 0 <= vx_max, wz_max in [0, 10], positive accelerations, timeout in [0.01, 10] s, "
             "glides in [0.01, 60] s, per-stride speeds positive, stride_max in [0, 2], the start command within the bounds)";
    case ConfigError::kReflex:
      return "reflex (hold_above_rad and max_knee_rad in [0, 30 deg], level_gain_per_s in [0, 100], early_above_rad in (0, 30 deg], "
             "raise_lift_rad in [0, 30 deg - knee_lift_rad], raise_fade_per_s in (0, 10])";
    case ConfigError::kStep:
      return "step (hip amplitudes in (0, 45 deg], splay_rad >= 0 with amplitude + splay <= 45 deg, "
             "knee_lift_rad in (0, 30 deg], lift_fraction in (0.05, 1])";
  }
  return "?";
}

template <Scalar T>
Controller<T>::Controller(const ControllerConfig& config, Gait gait)
    : config_(config),
      dt_s_(from_double<T>(1.0 / config.rate_hz)),
      sqrt_rate_(from_double<T>(boogie::sqrt(config.rate_hz))),
      max_step_rad_(from_double<T>(config.max_target_rate_rad_s / config.rate_hz)),
      mu_max_(from_double<T>(config.mu_max)),
      hip_amplitude_rad_(from_double<T>(config.step.hip_amplitude_rad)),
      tripod_hip_amplitude_rad_(from_double<T>(config.step.tripod_hip_amplitude_rad)),
      knee_lift_rad_(from_double<T>(config.step.knee_lift_rad)),
      lift_fraction_(from_double<T>(config.step.lift_fraction)),
      raise_per_lift_(from_double<T>(config.reflex.raise_lift_rad / (config.step.knee_lift_rad - robot::kKneeRange.min_rad))),
      pd_(PdTable<T>::from(config.pd)),
      cpg_(config.cpg, config.cpg_ticks_per_step / config.rate_hz, gait),
      reflex_(config.reflex, config.cpg_ticks_per_step / config.rate_hz),
      reflex_on_(config.reflex.enabled()),
      ticks_per_step_(config.cpg_ticks_per_step),
      oscillators_per_tick_(config.cpg_ticks_per_step > 1
                                ? (kJoints + config.cpg_ticks_per_step - 2) / (config.cpg_ticks_per_step - 1)
                                : kJoints) {
  for (std::uint32_t k = 0; k < ticks_per_step_; ++k) weight_[k] = from_double<T>(static_cast<double>(k) / ticks_per_step_);
  for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) {
    const robot::JointRange range = robot::joint_range(static_cast<robot::Joint>(j));
    q_min_rad_[j] = from_double<T>(range.min_rad);
    q_max_rad_[j] = from_double<T>(range.max_rad);
  }
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const double splay = config.mapping == JointMapping::kDefault ? splay_offset_rad(leg, config.step.splay_rad) : 0.0;
    hip_splay_rad_[leg] = from_double<T>(splay);
  }
  CpgInput<T> input{};
  const T theta = from_double<T>(aligned_theta_hk_rad(gait_pattern(gait).duty_factor, config.step.lift_fraction));
  for (T& t : input.theta_hk_rad) t = theta;
  reset(input);
}

template <Scalar T>
void Controller<T>::reset(const CpgInput<T>& input) {
  input_ = CpgInput<CpgT>{lit<CpgT>(1.0), {}};
  accept_input(input);
  cpg_.reset_to_pattern(input_.mu, input_.theta_hk_rad);
  x_prev_ = x_from_ = x_to_ = cpg_outputs();
  phase_ = 0;
  step_input_ = input_;
  if (ticks_per_step_ > 1) cpg_.couple(step_input_);  // the first step's couplings: its first tick advances
  map_targets(x_to_, false);
  out_.tau_Nm = {};
}

template <Scalar T>
std::array<T, robot::kNumJoints> Controller<T>::cpg_outputs() const {
  std::array<T, robot::kNumJoints> x;  // every entry written
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) x[i] = scalar_cast<T>(cpg_.states()[i].x);
  return x;
}

template <Scalar T>
void Controller<T>::accept_input(const CpgInput<T>& input) {
  if (is_finite(input.mu)) {
    input_.mu = scalar_cast<CpgT>(clamp(input.mu, T{}, mu_max_));
  } else {
    ++counters_.rejected_input;
  }
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    // Lags beyond two turns are meaningless and would not fit the CPG's Q4.27.
    if (is_finite(input.theta_hk_rad[leg]) && abs(input.theta_hk_rad[leg]) <= lit<T>(2.0 * math::kTwoPi)) {
      input_.theta_hk_rad[leg] = scalar_cast<CpgT>(input.theta_hk_rad[leg]);
    } else {
      ++counters_.rejected_input;
    }
  }
}

template <Scalar T>
void Controller<T>::map_targets(const std::array<T, robot::kNumJoints>& cpg_x, bool rate_limit) {
  const T beta = scalar_cast<T>(cpg_.duty_factor());
  if (!(map_beta_ == beta)) {  // only while a gait change glides
    map_beta_ = beta;
    const T stride = hip_amplitude_for(map_beta_, tripod_hip_amplitude_rad_, hip_amplitude_rad_);
    map_ = joint_map_table(config_.mapping, map_beta_, stride, knee_lift_rad_, lift_fraction_);
    shaped_map_stale_ = true;
  }
  if (shaped_map_stale_) shape_map();  // ... or the command moves the strides or the lift
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
    const Line& l = lines_[i];
    const T x = cpg_x[i];
    const T raw = l.offset_rad + l.gain_rad * x;
    const bool outside = raw < l.lo_rad || l.hi_rad < raw;
    T q_ref = outside ? clamp(raw, l.lo_rad, l.hi_rad) : raw;
    T qd_ref = outside ? T{} : l.gain_rad * per_second(x - x_prev_[i]);
    if (!l.feeds_descent && qd_ref < T{}) qd_ref = T{};
    if (rate_limit) {
      const T prev = out_.q_ref_rad[i];
      const T step = q_ref - prev;
      if (max_step_rad_ < abs(step)) {
        q_ref = prev + (step < T{} ? -max_step_rad_ : max_step_rad_);
        qd_ref = per_second(step < T{} ? -max_step_rad_ : max_step_rad_);
        ++counters_.target_rate_limited;
      }
    }
    out_.q_ref_rad[i] = q_ref;
    out_.qd_ref_rad_s[i] = qd_ref;
    x_prev_[i] = x;
  }
}

template <Scalar T>
void Controller<T>::advance(const CpgInput<T>& input) {
  accept_input(input);
  if (ticks_per_step_ == 1) {
    cpg_.step(input_);
    x_to_ = cpg_outputs();
    map_targets(x_to_, true);
  } else {
    // This tick's share of the CPG step: the oscillators in turn, then, in the last tick, the
    // couplings of the next step from the whole state. (Started at tick 0, the couplings come on
    // ticks ≡ 3 mod 4: never a tick with IMU frames or a new observation.)
    const std::uint32_t phase = phase_;
    if (phase + 1 < ticks_per_step_) {
      cpg_.advance(phase * oscillators_per_tick_, oscillators_per_tick_, step_input_);
      if (phase + 2 == ticks_per_step_) {  // the step is whole
        x_from_ = x_to_;
        x_to_ = cpg_outputs();
      }
    } else {
      step_input_ = input_;
      cpg_.begin_step(step_input_);
    }
    phase_ = phase + 1 == ticks_per_step_ ? 0 : phase + 1;
    // The targets glide from x_from_ to x_to_ by 1/ticks_per_step_ a tick, from the tick the step
    // became whole on.
    const T w = weight_[(phase + 2) % ticks_per_step_];
    std::array<T, robot::kNumJoints> x;  // every entry written
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) x[i] = x_from_[i] + (x_to_[i] - x_from_[i]) * w;
    map_targets(x, true);
  }
}

template <Scalar T>
void Controller<T>::shape_map() {
  // The stride scales each hip's swing. The lift scales the knee's rise above its stop:
  // lo + lift·(clamp(off + g·x, lo, hi) − lo) is clamp(lo + lift·(off − lo) + lift·g·x, lo,
  // lo + lift·(hi − lo)). At stride 1 and lift 1 these are the map's own numbers, exactly.
  shaped_map_ = map_;
  const T lo = q_min_rad_[1];
  const T lift = shape_.lift;
  knee_top_rad_ = lo + lift * (q_max_rad_[1] - lo);
  shaped_map_[1].offset_rad = lo + lift * (map_[1].offset_rad - lo);
  shaped_map_[1].gain_rad = lift * map_[1].gain_rad;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const std::size_t i = leg * robot::kJointsPerLeg;
    lines_[i] = {map_[0].offset_rad + hip_splay_rad_[leg], map_[0].gain_rad * shape_.stride[leg], q_min_rad_[0], q_max_rad_[0],
                 map_[0].feeds_descent};
    lines_[i + 2] = {map_[2].offset_rad, map_[2].gain_rad, q_min_rad_[2], q_max_rad_[2], map_[2].feeds_descent};
  }
  fold_knees();
  shaped_map_stale_ = false;
}

template <Scalar T>
void Controller<T>::fold_knees() {
  // The raise scales the lift's rise above the stop as the command's lift does (shape_map), the
  // moment it starts unchanged; the leveling moves each knee's whole line up; the hold raises its
  // lower clamp (never above the lifted top: a foot held high still lifts from there).
  const T lo = q_min_rad_[1];
  const T scale = lit<T>(1.0) + reflex_.lift_raise() * raise_per_lift_;
  const T offset = lo + scale * (shaped_map_[1].offset_rad - lo);
  const T gain = scale * shaped_map_[1].gain_rad;
  const T top = lo + scale * (knee_top_rad_ - lo);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const T shift = reflex_.shift_rad()[leg];
    const T held = reflex_.hold_rad()[leg];
    const T floor = lo < held ? held : lo;
    const T leg_top = top + shift;
    const T hi = q_max_rad_[1] < leg_top ? q_max_rad_[1] : leg_top;
    const T bottom = floor + shift;
    lines_[leg * robot::kJointsPerLeg + 1] = {offset + shift, gain, hi < bottom ? hi : bottom, hi, shaped_map_[1].feeds_descent};
  }
}

template <Scalar T>
void Controller<T>::feel(const Feel<T>& feel) {
  if (!feel.walking || feel.q_rad == nullptr || feel.contact == nullptr || feel.rpy_rad == nullptr) {
    if (reflex_.clear()) fold_knees();
    return;
  }
  ReflexInputs<T> in;
  in.contact = *feel.contact;
  in.roll_rad = (*feel.rpy_rad)[0];
  in.pitch_rad = (*feel.rpy_rad)[1];
  const T lo = q_min_rad_[1];
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const std::size_t i = leg * robot::kJointsPerLeg + 1;
    in.knee_rad[leg] = (*feel.q_rad)[i];
    const Line& knee = lines_[i];  // its offset less the leveling's shift: the raised map's own
    const T raw = knee.offset_rad - reflex_.shift_rad()[leg] + knee.gain_rad * x_to_[i];
    in.map_knee_rad[leg] = raw < lo ? lo : raw;
  }
  if (reflex_.update(in)) fold_knees();
}

template <Scalar T>
void Controller<T>::set_shape(const GaitShape<T>& shape) {
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    if (is_finite(shape.stride[leg])) {
      shape_.stride[leg] = clamp(shape.stride[leg], lit<T>(-2.0), lit<T>(2.0));
    } else {
      ++counters_.rejected_input;
    }
  }
  if (is_finite(shape.lift)) {
    shape_.lift = clamp(shape.lift, T{}, lit<T>(1.0));
  } else {
    ++counters_.rejected_input;
  }
  shaped_map_stale_ = true;
}

template <Scalar T>
void Controller<T>::set_targets(const std::array<T, robot::kNumJoints>& q_ref_rad) {
  out_.q_ref_rad = q_ref_rad;
  out_.qd_ref_rad_s = {};
}

template <Scalar T>
const TickOutput<T>& Controller<T>::drive(const JointSensors<T>& sensors) {
  counters_.non_finite_sensor +=
      pd_all_joints(pd_, out_.q_ref_rad, out_.qd_ref_rad_s, sensors.q_rad, sensors.qd_rad_s, out_.tau_Nm);
  return out_;
}

template class Controller<float>;
template class Controller<Q7_24>;
template class Controller<double>;

}  // namespace boogie::core
