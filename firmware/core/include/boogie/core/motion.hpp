// What a host commands and how the firmware obeys: the robot's modes (idle, standing up, stand,
// walk, sitting down, sit, safe) as a state machine over the host's mode frames, the motion
// command (forward speed, yaw rate) clamped, rate-limited and dropped when the host falls silent,
// and the map from that command to the gait: a signed stride per leg and the feet's lift.
//
// States (docs/ARCHITECTURE.md, "Commanding the robot"):
//
//   IDLE ──stand/walk/sit──▶ STANDING UP ──done──▶ STAND ◀──stand/sit── WALK
//     ▲                          ▲   │ sit            │ walk ──────────────▲
//     │ idle (from any)          │   ▼                │ sit (once still)
//   SAFE ◀──safe (from any)      └── SITTING DOWN ◀───┘ ──done──▶ SIT ──stand/walk──▶ STANDING UP
//
// IDLE and SAFE power the servos off (zero torque, the enable bit cleared); SAFE is left only by an
// idle request. STANDING UP glides the targets from the pose the robot is in to the stand pose;
// SITTING DOWN from the stand pose to the sit pose (the body lowered onto its folded legs). In WALK
// the gait's activity follows the command: a zero command, or a host silent for the timeout,
// brings the stride and the lift to zero (the robot stands, the servos powered) and a command
// brings them back. An e-stop, and the supervisor's SAFE on bad feedback, are the node's
// (firmware_node.hpp) and override every mode.
#pragma once

#include <array>
#include <cstdint>

#include "boogie/common/can/protocol.hpp"
#include "boogie/common/robot.hpp"
#include "boogie/common/scalar.hpp"
#include "boogie/core/cpg.hpp"
#include "boogie/core/gait.hpp"

namespace boogie::core {

enum class RobotMode : std::uint8_t { kIdle, kStandingUp, kStand, kWalk, kSittingDown, kSit, kSafe };
inline constexpr std::uint8_t kRobotModeCount = 7;

constexpr const char* robot_mode_name(RobotMode m) {
  switch (m) {
    case RobotMode::kIdle: return "idle";
    case RobotMode::kStandingUp: return "standing-up";
    case RobotMode::kStand: return "stand";
    case RobotMode::kWalk: return "walk";
    case RobotMode::kSittingDown: return "sitting-down";
    case RobotMode::kSit: return "sit";
    case RobotMode::kSafe: return "safe";
  }
  return "?";
}

/// The bare tripod's speed at stride 1 (μ = 1, its aligned lags) on flat ground under earth
/// gravity [m/s] (docs/MEASUREMENTS.md, "Commanding the robot").
inline constexpr double kTunedTripodSpeed_mps = 0.2114;

/// The command's bounds, its rates, the host timeout and the map to the gait. Tuned under earth
/// gravity; for_gravity() scales it by Froude number with the rest of the controller.
struct MotionConfig {
  double vx_min_mps = -0.15;  ///< forward speed bounds: the host's values beyond are clamped and counted
  double vx_max_mps = 0.35;
  double wz_max_rad_s = 0.6;  ///< yaw rate bound, either way
  /// The command's largest change per second (per tick: / rate_hz). 1 m/s² stops 0.3 m/s in 0.3 s.
  double accel_mps2 = 1.0;
  double yaw_accel_rad_s2 = 3.0;
  /// A host silent this long [s] (no motion frame accepted) is taken as a zero command: the robot
  /// stands, powered, and walks again when frames return. 200 ms: 20 motion periods, so no loss a
  /// working bus shows (the fault campaign's 10 % drop loses 3 in a row about once a minute)
  /// trips it, and the robot at its top speed covers 7 cm in it, half its trunk's radius.
  double host_timeout_s = 0.2;
  /// Below both, a command is "stand still": the gait fades out.
  double still_vx_mps = 0.005;
  double still_wz_rad_s = 0.01;
  /// Time for the gait's activity (stride and lift) to fade between 0 and 1 [s].
  double gait_fade_s = 0.25;
  double stand_up_s = 1.0;  ///< STANDING UP's glide
  double sit_down_s = 1.0;  ///< SITTING DOWN's glide
  /// The map: a stride of 1 (every hip at the gait's full swing) walks this fast (the speed of
  /// other strides: kSpeedOfStride), and a stride of ±1 on the right and ∓1 on the left legs turns
  /// this fast on the spot (measured: docs/MEASUREMENTS.md, "Commanding the robot"). A leg's
  /// stride is clamped to ±stride_max.
  double speed_per_stride_mps = kTunedTripodSpeed_mps;
  double yaw_rate_per_stride_rad_s = 1.03;
  double stride_max = 1.5;
  /// Heading hold: while the gait walks at full activity, the yaw-rate error (command − the IMU's
  /// rate) is integrated into a heading error, and gain × it is added to the turn, within
  /// ±heading_trim_max; made into the strides every heading_period_ticks (20 Hz), not every tick.
  /// Without it, the open-loop tripod drifts 1-2° in 10 s (docs/MEASUREMENTS.md).
  double heading_gain_per_s = 0.5;
  double heading_trim_max_rad_s = 0.05;
  std::uint16_t heading_period_ticks = 50;
  /// Before any host has been heard the robot is in this mode (IDLE on a robot that waits for its
  /// host; WALK for the simulator's walks that have none), in WALK with this command.
  RobotMode start_mode = RobotMode::kWalk;
  double start_vx_mps = kTunedTripodSpeed_mps;  ///< stride 1: the tuned tripod
  double start_wz_rad_s = 0.0;
};

/// The sit pose: hips centred, knees up 20°, ankles at the middle of their range (−90°) as they
/// stand: the hips 3.7 cm above the ground (8.3 cm standing), the feet still carrying the body.
inline constexpr std::array<double, robot::kJointsPerLeg> kSitPose_rad{robot::kHipRange.mid_rad(), 20.0 * robot::kDegToRad,
                                                                        robot::kAnkleRange.mid_rad()};

/// A motion command in the body frame.
template <Scalar T>
struct MotionCommand {
  T vx_mps{};
  T vy_mps{};
  T wz_rad_s{};
};

/// What the firmware heard from a host since the last tick (the node fills it after the E2E check).
struct HostInbox {
  bool mode_new = false;
  can::HostMode mode{};
  bool motion_new = false;
  can::HostMotion motion{};
};

struct HostCounters {
  std::uint32_t modes = 0;     ///< mode frames accepted
  std::uint32_t motions = 0;   ///< motion frames accepted
  std::uint32_t rejected = 0;  ///< mode frames with an unknown mode or gait: ignored
  std::uint32_t clamped = 0;   ///< motion frames with a value out of range: clamped (vy: this gait cannot strafe, so 0)
  std::uint32_t timeouts = 0;  ///< silences of the host timeout
};

/// The modes' state machine and the command it passes on.
template <Scalar T>
class ModeMachine {
 public:
  /// `rate_hz`: the control tick rate.
  ModeMachine(const MotionConfig& c, double rate_hz)
      : vx_min_(from_double<T>(c.vx_min_mps)),
        vx_max_(from_double<T>(c.vx_max_mps)),
        wz_max_(from_double<T>(c.wz_max_rad_s)),
        vx_step_(from_double<T>(c.accel_mps2 / rate_hz)),
        wz_step_(from_double<T>(c.yaw_accel_rad_s2 / rate_hz)),
        still_vx_(from_double<T>(c.still_vx_mps)),
        still_wz_(from_double<T>(c.still_wz_rad_s)),
        fade_step_(from_double<T>(1.0 / (c.gait_fade_s * rate_hz))),
        stand_up_step_(from_double<T>(1.0 / (c.stand_up_s * rate_hz))),
        sit_down_step_(from_double<T>(1.0 / (c.sit_down_s * rate_hz))),
        timeout_ticks_(static_cast<std::uint32_t>(c.host_timeout_s * rate_hz + 0.5)),
        mode_(c.start_mode),
        requested_(c.start_mode) {
    if (mode_ == RobotMode::kWalk) {  // placed walking: at its command from the first tick
      target_.vx_mps = clamp(from_double<T>(c.start_vx_mps), vx_min_, vx_max_);
      target_.wz_rad_s = clamp(from_double<T>(c.start_wz_rad_s), -wz_max_, wz_max_);
      command_ = target_;
      activity_ = active(target_) ? lit<T>(1.0) : T{};
    }
  }

  /// The host's frames of this tick, then the tick: the mode's step, the command's and the
  /// activity's. Returns true when the mode changed (the control law then takes its new pose).
  bool tick(const HostInbox& in, std::uint32_t now_tick) {
    if (in.mode_new) take(in.mode);
    if (in.motion_new) take(in.motion, now_tick);
    if (heard_motion_ && !silent_ && now_tick - last_motion_tick_ >= timeout_ticks_) {
      silent_ = true;
      target_ = {};
      ++counters_.timeouts;
    }
    const RobotMode before = mode_;
    step_mode();
    const bool walking = mode_ == RobotMode::kWalk && active(target_);
    activity_ = toward(activity_, walking ? lit<T>(1.0) : T{}, fade_step_);
    const MotionCommand<T> goal = mode_ == RobotMode::kWalk ? target_ : MotionCommand<T>{};
    command_.vx_mps = toward(command_.vx_mps, goal.vx_mps, vx_step_);
    command_.wz_rad_s = toward(command_.wz_rad_s, goal.wz_rad_s, wz_step_);
    return mode_ != before;
  }

  RobotMode mode() const { return mode_; }
  RobotMode requested() const { return requested_; }
  /// The gait the host asked for (the one the law started with until then).
  bool gait_requested(Gait& g) const {
    g = gait_;
    return gait_heard_;
  }
  bool servos_on() const { return mode_ != RobotMode::kIdle && mode_ != RobotMode::kSafe; }
  /// The command in force: clamped, rate-limited, zero outside WALK.
  const MotionCommand<T>& command() const { return command_; }
  /// The host's latest command after the clamp (zero once it fell silent).
  const MotionCommand<T>& target() const { return target_; }
  /// The gait's activity in [0, 1]: its stride and lift; 0 stands.
  T activity() const { return activity_; }
  /// Progress of STANDING UP or SITTING DOWN in [0, 1] (1 in every other mode).
  T posture_progress() const { return progress_; }
  bool host_silent() const { return silent_; }
  const HostCounters& counters() const { return counters_; }

 private:
  static constexpr T toward(T v, T goal, T step) {
    if (v < goal) return goal - v < step ? goal : v + step;
    return v - goal < step ? goal : v - step;
  }
  bool active(const MotionCommand<T>& c) const { return !(abs(c.vx_mps) < still_vx_) || !(abs(c.wz_rad_s) < still_wz_); }

  void take(const can::HostMode& m) {
    const auto mode = static_cast<std::uint8_t>(m.mode);
    if (mode >= can::kHostModeCount || m.gait >= kAllGaits.size()) {
      ++counters_.rejected;
      return;
    }
    ++counters_.modes;
    gait_ = static_cast<Gait>(m.gait);
    gait_heard_ = true;
    switch (m.mode) {
      case can::HostModeKind::kIdle: requested_ = RobotMode::kIdle; break;
      case can::HostModeKind::kStand: requested_ = RobotMode::kStand; break;
      case can::HostModeKind::kWalk: requested_ = RobotMode::kWalk; break;
      case can::HostModeKind::kSit: requested_ = RobotMode::kSit; break;
      case can::HostModeKind::kSafe: requested_ = RobotMode::kSafe; break;
    }
  }

  void take(const can::HostMotion& m, std::uint32_t now_tick) {
    ++counters_.motions;
    heard_motion_ = true;
    silent_ = false;
    last_motion_tick_ = now_tick;
    const T vx = from_int<T>(m.vx) * lit<T>(can::kSpeedLsb_mps);
    const T wz = from_int<T>(m.wz) * lit<T>(can::kRateLsb_rad_s);
    target_.vx_mps = clamp(vx, vx_min_, vx_max_);
    target_.wz_rad_s = clamp(wz, -wz_max_, wz_max_);
    target_.vy_mps = T{};
    if (!(target_.vx_mps == vx) || !(target_.wz_rad_s == wz) || m.vy != 0) ++counters_.clamped;
  }

  /// One step toward the requested mode.
  void step_mode() {
    if (requested_ == RobotMode::kSafe) {
      mode_ = RobotMode::kSafe;
      return;
    }
    if (requested_ == RobotMode::kIdle) {
      mode_ = RobotMode::kIdle;
      return;
    }
    switch (mode_) {
      case RobotMode::kSafe: return;  // left only by an idle request
      case RobotMode::kIdle: begin(RobotMode::kStandingUp); return;
      case RobotMode::kStandingUp:
        progress_ = toward(progress_, lit<T>(1.0), stand_up_step_);
        if (!(progress_ < lit<T>(1.0))) mode_ = RobotMode::kStand;
        return;
      case RobotMode::kStand:
        if (requested_ == RobotMode::kWalk) {
          mode_ = RobotMode::kWalk;
        } else if (requested_ == RobotMode::kSit && activity_ == T{}) {
          begin(RobotMode::kSittingDown);
        }
        return;
      case RobotMode::kWalk:
        if (requested_ != RobotMode::kWalk) mode_ = RobotMode::kStand;  // the gait fades out there
        return;
      case RobotMode::kSittingDown:
        if (requested_ != RobotMode::kSit) {
          begin(RobotMode::kStandingUp);
          return;
        }
        progress_ = toward(progress_, lit<T>(1.0), sit_down_step_);
        if (!(progress_ < lit<T>(1.0))) mode_ = RobotMode::kSit;
        return;
      case RobotMode::kSit:
        if (requested_ != RobotMode::kSit) begin(RobotMode::kStandingUp);
        return;
    }
  }
  void begin(RobotMode glide) {
    mode_ = glide;
    progress_ = T{};
  }

  T vx_min_, vx_max_, wz_max_, vx_step_, wz_step_, still_vx_, still_wz_, fade_step_, stand_up_step_, sit_down_step_;
  std::uint32_t timeout_ticks_;
  RobotMode mode_;
  RobotMode requested_;
  Gait gait_ = Gait::kTripod;
  bool gait_heard_ = false;
  MotionCommand<T> target_{};
  MotionCommand<T> command_{};
  T activity_{};
  T progress_{lit<T>(1.0)};
  bool heard_motion_ = false;
  bool silent_ = false;
  std::uint32_t last_motion_tick_ = 0;
  HostCounters counters_{};
};

/// The ticks the firmware does its host work on (the host's frames checked and decoded, the
/// strides remade): one of each CPG step's four, the one with no IMU frames, heartbeats (both on
/// multiples of 4), couplings (3 of 4), or the policy's observation (multiples of 50) or action
/// (9 after it, odd). Measured on the M4F, host work on those ticks took them to 10,080-10,480
/// instructions, over the budget of 10,000 (docs/MEASUREMENTS.md, "The MCU port").
constexpr bool host_work_tick(std::uint32_t tick) { return tick % 4 == 2 && tick % 50 != 0; }

/// The heading hold (MotionConfig): the yaw-rate error integrated while walking, its trim made
/// every period.
template <Scalar T>
class HeadingHold {
 public:
  HeadingHold(const MotionConfig& c, double rate_hz)
      : dt_(from_double<T>(1.0 / rate_hz)),
        gain_(from_double<T>(c.heading_gain_per_s)),
        error_max_(from_double<T>(c.heading_trim_max_rad_s / c.heading_gain_per_s)),
        period_(c.heading_period_ticks == 0 ? 1 : c.heading_period_ticks) {}

  /// One tick: `walking` at full activity, commanding `wz`, the IMU reading `measured`. The trim
  /// moves on one tick of each period.
  void tick(std::uint32_t tick, bool walking, T wz, T measured) {
    if (!walking) {
      error_ = T{};
    } else {
      error_ = clamp(error_ + (wz - measured) * dt_, -error_max_, error_max_);
    }
    if (tick % period_ == kPhase % period_) trim_ = gain_ * error_;
  }
  /// What the hold adds to the commanded yaw rate [rad/s].
  T trim() const { return trim_; }

 private:
  /// The tick of the period the trim is made on: 26, a host_work_tick().
  static constexpr std::uint32_t kPhase = 26;
  T dt_, gain_, error_max_;
  std::uint32_t period_;
  T error_{};
  T trim_{};
};

/// Which side a leg is on for turning: +1 for the right legs (4, 5, 6), −1 for the left. A yaw
/// to the left (ωz > 0) strides the right legs forward and the left back.
constexpr int turn_side(std::size_t leg) { return robot::is_left(leg) ? -1 : 1; }

/// Forward speed against stride, the tripod at μ = 1 with its aligned lags on flat ground under
/// earth gravity (10 s walks, the cycles' means after 1 s; docs/MEASUREMENTS.md, "Commanding the
/// robot"): {stride, speed / speed at stride 1}. Short strides walk less than in proportion (the
/// lift and set-down take the same time whatever the stride); backwards mirrors forwards within
/// 1 %. Stride 1 is the unit: its speed is speed_per_stride_mps, by definition (interpolated
/// between its neighbours it is 0.2114 m/s). The map inverts it piecewise linearly.
inline constexpr std::array<std::array<double, 2>, 13> kSpeedOfStride{{{0.0, 0.0},
                                                                        {0.0943, 0.0279},
                                                                        {0.2358, 0.1069},
                                                                        {0.3774, 0.1868},
                                                                        {0.5189, 0.3198},
                                                                        {0.6604, 0.4948},
                                                                        {0.8019, 0.7010},
                                                                        {0.9434, 0.9111},
                                                                        {1.0, 1.0},
                                                                        {1.0849, 1.1339},
                                                                        {1.2264, 1.3482},
                                                                        {1.3679, 1.5326},
                                                                        {1.5094, 1.6887}}};

/// The command's stride for every leg, scaled by the activity: the stride that walks |vx|
/// (kSpeedOfStride inverted) with vx's sign on every leg, plus ± ωz / yaw_rate_per_stride by side,
/// each clamped to ±stride_max. A negative stride walks that leg backwards (its hip sweeps forward
/// in stance).
template <Scalar T>
struct StrideMap {
  static constexpr std::size_t kPoints = kSpeedOfStride.size();
  T speed_per_stride, inverse_yaw, stride_max;
  std::array<T, kPoints> speed{};  ///< kSpeedOfStride's speeds, per speed at stride 1
  std::array<T, kPoints> stride{};
  std::array<T, kPoints> slope{};  ///< d stride / d speed from point k to k + 1

  static constexpr StrideMap from(const MotionConfig& c) {
    StrideMap m{from_double<T>(c.speed_per_stride_mps), from_double<T>(1.0 / c.yaw_rate_per_stride_rad_s), from_double<T>(c.stride_max)};
    for (std::size_t k = 0; k < kPoints; ++k) {
      m.stride[k] = from_double<T>(kSpeedOfStride[k][0]);
      m.speed[k] = from_double<T>(kSpeedOfStride[k][1]);
      const std::size_t j = k + 1 < kPoints ? k + 1 : k;
      const std::size_t i = j == k ? k - 1 : k;
      m.slope[k] = from_double<T>((kSpeedOfStride[j][0] - kSpeedOfStride[i][0]) / (kSpeedOfStride[j][1] - kSpeedOfStride[i][1]));
    }
    return m;
  }

  /// The stride that walks `u` (a speed per speed at stride 1, >= 0); beyond the table, its last slope.
  constexpr T stride_for(T u) const {
    std::size_t k = 0;
    while (k + 2 < kPoints && !(u < speed[k + 1])) ++k;  // at most kPoints − 2 steps
    return stride[k] + (u - speed[k]) * slope[k];
  }

  /// The gait's shape for command `c` at `activity` (the lift is the activity).
  constexpr GaitShape<T> shape(const MotionCommand<T>& c, T activity) const {
    const T u = c.vx_mps / speed_per_stride;  // a division, not a product: the start command is exactly stride 1
    const T forward = u < T{} ? -stride_for(-u) : stride_for(u);
    const T turn = c.wz_rad_s * inverse_yaw;
    GaitShape<T> s;
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const T raw = turn_side(leg) > 0 ? forward + turn : forward - turn;
      s.stride[leg] = clamp(raw, -stride_max, stride_max) * activity;
    }
    s.lift = activity;
    return s;
  }
};

}  // namespace boogie::core
