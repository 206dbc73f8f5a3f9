// One control tick of the firmware: CPG step -> joint targets -> PD -> ±10 N·m commands.
// Everything lives in fixed-size members; no heap, no I/O. The same source runs in float and in
// Q7.24 (`Controller<float>`, `Controller<Q7_24>`).
#pragma once

#include <array>
#include <cstdint>

#include "boogie/common/robot.hpp"
#include "boogie/common/scalar.hpp"
#include "boogie/core/cpg.hpp"
#include "boogie/core/joint_map.hpp"
#include "boogie/core/motion.hpp"
#include "boogie/core/pd.hpp"
#include "boogie/core/reflex.hpp"

namespace boogie::core {

inline constexpr std::uint32_t kMaxCpgTicksPerStep = 10;

struct ControllerConfig {
  double rate_hz = 1000.0;  ///< tick rate, in [100, 10000]
  CpgConfig cpg{};
  JointMapping mapping = JointMapping::kDefault;
  StepShape step{};  ///< only for JointMapping::kDefault
  std::array<PdGains, robot::kJointsPerLeg> pd = kDefaultPdGains;
  /// Largest change of a joint target per second [rad/s]; per tick it is this / rate_hz.
  /// Never reached in steady walking (test GaitSwitch.TheTargetLimitNeverBindsInSteadyWalking);
  /// it bounds what a gait change, a μ step or a fault can do to the targets.
  double max_target_rate_rad_s = 50.0;
  double mu_max = robot::kPi;  ///< amplitude inputs are clamped to [0, mu_max]; mu_max <= 3.5
  /// The CPG takes one step every this many ticks (1..kMaxCpgTicksPerStep), its work spread over
  /// them (the couplings in the first, the oscillators shared among the others), and the targets
  /// follow it interpolated at the tick rate, one CPG step behind. 4 (a 250 Hz CPG for a ≈1 Hz
  /// gait) keeps every tick within the MCU's budget; the thesis steps at the tick rate (1)
  /// (docs/ARCHITECTURE.md, "MCU").
  std::uint32_t cpg_ticks_per_step = 4;
  /// The host's command: bounds, rates, timeout, the map to the strides, the start-up mode.
  MotionConfig motion{};
  /// The touchdown hold, the raised lift and the leveling (reflex.hpp); off in the thesis preset.
  ReflexConfig reflex{};

  static constexpr ControllerConfig thesis() {
    ControllerConfig c;
    c.cpg = CpgConfig::thesis();
    c.mapping = JointMapping::kIdentity;
    c.pd = kThesisPdGains;
    c.cpg_ticks_per_step = 1;
    c.reflex = ReflexConfig::off();
    return c;
  }
};

enum class ConfigError : std::uint8_t {
  kOk,
  kRate,
  kAlpha,
  kOmega,
  kSharpness,
  kCoupling,
  kTransition,
  kGains,
  kTargetRate,
  kMuMax,
  kStep,
  kCpgTicksPerStep,
  kMotion,
  kReflex,
};

/// The controller `config` (tuned under earth gravity) for gravity g [m/s²], by dynamic similarity
/// (equal Froude number): with s = √(g/g_earth) every rate runs s times as fast (ω_sw, α, the
/// coupling gains, the target slew limit; the gait transition takes 1/s as long) and the PD gains
/// follow the weight they hold, Kp·s² and Kd·s. The command follows: speeds and yaw rates ·s,
/// accelerations ·s², times /s. Measured on the plant (docs/ARCHITECTURE.md,
/// "Walking"): with the earth tuning unscaled the robot hops under mars and moon gravity.
/// g must be positive; the result still goes through validate().
ControllerConfig for_gravity(const ControllerConfig& config, double gravity_mps2);

/// Checks every field against its range; the first bad one is returned.
ConfigError validate(const ControllerConfig& config);
/// Name of the field a ConfigError is about, e.g. "rate_hz".
const char* config_error_field(ConfigError error);

template <Scalar T>
struct JointSensors {
  std::array<T, robot::kNumJoints> q_rad{};
  std::array<T, robot::kNumJoints> qd_rad_s{};
};

template <Scalar T>
struct TickOutput {
  std::array<T, robot::kNumJoints> q_ref_rad{};
  std::array<T, robot::kNumJoints> qd_ref_rad_s{};
  std::array<T, robot::kNumJoints> tau_Nm{};  ///< always within ±kServoTorqueLimit_Nm
};

/// Event counters of the tick; they only grow, and the port decides what to show.
struct ControllerCounters {
  std::uint32_t non_finite_sensor = 0;  ///< joint ticks commanded 0 N·m for a non-finite input
  std::uint32_t rejected_input = 0;     ///< CPG inputs that were not finite and were ignored
  std::uint32_t target_rate_limited = 0;  ///< joint ticks whose target change hit the rate limit (not a fault)
};

/// What the reflexes feel each tick (ControlLaw passes the node's latest).
template <Scalar T>
struct Feel {
  bool walking = false;  ///< false: every hold and offset is let go
  const std::array<T, robot::kNumJoints>* q_rad = nullptr;
  const std::array<bool, robot::kNumLegs>* contact = nullptr;
  const std::array<T, 3>* rpy_rad = nullptr;
};

template <Scalar T>
class Controller {
 public:
  using CpgT = cpg_number_t<T>;  ///< number type of the CPG inside (float, or Q4.27 for Q7.24)

  /// `config` must have passed validate().
  explicit Controller(const ControllerConfig& config, Gait gait = Gait::kTripod);

  /// Puts the CPG on its pattern at amplitude mu with the given lags, targets following it.
  void reset(const CpgInput<T>& input);
  void set_gait(Gait gait) { cpg_.set_gait(gait); }

  /// Advances one tick: advance() then drive(). Non-finite μ, and θ_h^k that is not finite or
  /// beyond ±4π, keep their previous value; μ is clamped to [0, mu_max]; the CPG reads them when
  /// it begins a step.
  /// Cost: this tick's share of a Cpg step plus 18 map/limit/PD evaluations.
  const TickOutput<T>& tick(const JointSensors<T>& sensors, const CpgInput<T>& input) {
    advance(input);
    return drive(sensors);
  }
  /// The tick's targets from the CPG (output().q_ref_rad).
  void advance(const CpgInput<T>& input);
  /// Whether this tick updates the reflexes (ControllerConfig::reflex): once a CPG step, on its
  /// second tick (the IMU's frames came on the first); with one tick a step, every tick.
  bool reflex_due() const { return reflex_on_ && (phase_ == kReflexPhase || ticks_per_step_ == 1); }
  /// What the reflexes read, before advance() on a tick they are due; they change the knees'
  /// maps from this tick on. Without a call (or with the reflexes off) the map is the CPG's alone.
  void feel(const Feel<T>& feel);
  /// The strides and lift the map applies from the next advance() on (until then every stride and
  /// the lift are 1). A value that is not finite keeps its previous one; strides are clamped to ±2,
  /// the lift to [0, 1]. They are folded into each leg's map once, not applied every tick.
  void set_shape(const GaitShape<T>& shape);
  /// Replaces the tick's targets (a posture the control law glides through), at rest.
  void set_targets(const std::array<T, robot::kNumJoints>& q_ref_rad);
  /// The PD's torques towards the tick's targets.
  const TickOutput<T>& drive(const JointSensors<T>& sensors);

  const Cpg<CpgT>& cpg() const { return cpg_; }
  Cpg<CpgT>& cpg() { return cpg_; }
  const TickOutput<T>& output() const { return out_; }
  const ControllerCounters& counters() const { return counters_; }
  T dt_s() const { return dt_s_; }
  T max_target_step_rad() const { return max_step_rad_; }

 private:
  void accept_input(const CpgInput<T>& input);
  /// The CPG's outputs x, one per joint, in T.
  std::array<T, robot::kNumJoints> cpg_outputs() const;
  /// The gait's map with the shape in it: each hip's splay and stride, the knee's lift (a few
  /// products: the command's ramps remake it every tick).
  void shape_map();
  /// Every knee's line from the shaped map and the reflexes' raise, offsets and holds.
  void fold_knees();
  /// The CPG step's tick the reflexes update on (with one tick a step: every tick).
  static constexpr std::uint32_t kReflexPhase = 1;
  /// Targets from the CPG outputs `x` (one per joint).
  void map_targets(const std::array<T, robot::kNumJoints>& x, bool rate_limit);

  ControllerConfig config_;
  /// Per tick -> per second: multiply by √rate twice (the rate itself, 1000, does not fit Q7.24).
  T per_second(T per_tick) const { return (per_tick * sqrt_rate_) * sqrt_rate_; }

  T dt_s_;
  T sqrt_rate_;  ///< √rate_hz
  T max_step_rad_;
  T mu_max_;
  T hip_amplitude_rad_;
  T tripod_hip_amplitude_rad_;
  T knee_lift_rad_;
  T lift_fraction_;
  T raise_per_lift_;  ///< ReflexConfig::raise_lift_rad over the lift's rise above the knee's stop
  GaitShape<T> shape_{};
  PdTable<T> pd_;
  std::array<T, robot::kJointsPerLeg> q_min_rad_{};  ///< joint ranges, converted once
  std::array<T, robot::kJointsPerLeg> q_max_rad_{};
  std::array<T, robot::kNumLegs> hip_splay_rad_{};  ///< per-leg hip offset of the default map
  Cpg<CpgT> cpg_;
  CpgInput<CpgT> input_{};
  JointMapTable<T> map_{};         ///< the gait's map at β (map_beta_)
  JointMapTable<T> shaped_map_{};  ///< ... with the lift in the knee's (the hips' are per leg, below)
  /// Each joint's target line, q_ref = clamp(offset + gain·x, lo, hi): the shaped map with each
  /// hip's splay and stride and each knee's reflexes folded in.
  struct Line {
    T offset_rad;
    T gain_rad;
    T lo_rad;
    T hi_rad;
    bool feeds_descent;  ///< JointMap::feeds_descent
  };
  std::array<Line, robot::kNumJoints> lines_{};
  T knee_top_rad_{};               ///< the lifted knee's upper clamp
  Reflexes<T> reflex_;
  bool reflex_on_;
  bool shaped_map_stale_ = true;   ///< the shape or map_ moved since shaped_map_ was made
  T map_beta_{};  ///< β map_ was made for
  std::array<T, robot::kNumJoints> x_prev_{};  ///< the outputs the targets followed last tick
  std::uint32_t ticks_per_step_;
  std::uint32_t oscillators_per_tick_;  ///< advanced in each tick after a step's first
  std::uint32_t phase_ = 0;             ///< this tick's place in the CPG step, 0 .. ticks_per_step_ − 1
  CpgInput<CpgT> step_input_{};         ///< what the step under way began with
  std::array<T, robot::kNumJoints> x_from_{};  ///< outputs of the step before last ...
  std::array<T, robot::kNumJoints> x_to_{};    ///< ... and of the last whole step: the targets glide between them
  std::array<T, kMaxCpgTicksPerStep> weight_{};  ///< k / ticks_per_step_
  TickOutput<T> out_{};
  ControllerCounters counters_{};
};

extern template class Controller<float>;
extern template class Controller<Q7_24>;
extern template class Controller<double>;

}  // namespace boogie::core
