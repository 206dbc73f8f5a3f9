// The firmware's feedback from what it senses into the joint map (issue 22, point 3): two
// reflexes on the knees, updated at the CPG's rate from the foot contacts, the measured knee
// angles and the IMU's roll and pitch.
//
// - The touchdown hold. A foot that meets the ground while its knee is still well above where the
//   map puts it (a block, a bump: the touchdown came early) is held there for the stance: the
//   knee's lower clamp rises to the angle it landed at, until the next lift passes it. Without it
//   the PD drives the knee on to its 0° stop and the leg pushes its side of the trunk up by the
//   height it landed on.
// - The raised lift. A touchdown that comes early (the ground is not where the map expected it)
//   raises every knee's lift, by up to raise_lift_rad at once; it fades over the seconds that give
//   no early touchdown. Flat ground never raises it, so there the gait costs what it did.
// - The leveling. The hips' heights from the trunk's tilt are integrated into knee offsets that
//   bend the high side's knees (the foot rises ≈ L_f·δ relative to the trunk), the lowest leg's at
//   0. One-sided: in stance the knee sits on its 0° stop, so no leg can reach further down. The
//   lift rides on the offset, so a bent leg still lifts its foot as high above where it stands.
//
// A late touchdown (a hole) gets no reflex for the same reason: the stance leg is already at its
// full reach. Measured and chosen: docs/ARCHITECTURE.md, "Reflexes".
#pragma once

#include <array>
#include <cstdint>

#include "boogie/common/math.hpp"
#include "boogie/common/robot.hpp"
#include "boogie/common/scalar.hpp"

namespace boogie::core {

struct ReflexConfig {
  /// A touchdown (a foot's first contact after its lift began) with the knee more than this above
  /// the map's target [rad] holds the knee where it landed for the stance. 0 turns the hold off:
  /// the default, since it measured worse (a held knee carries the stance on its servo's PD,
  /// not on its stop).
  double hold_above_rad = 0.0;
  /// Gain of the leveling [1/s]: each second the integrated tilt grows by this times the measured
  /// roll and pitch. 0 turns the leveling off.
  double level_gain_per_s = 3.0;
  /// Whether the leveling also answers a nose-up pitch (by bending the front knees). Measured:
  /// up a 15° slope that cost a sixth of the way walked, onto 2 cm blocks it gained a quarter
  /// (docs/ARCHITECTURE.md, "Reflexes"); a nose-down pitch (downhill, off a block) is always levelled.
  bool level_nose_up = false;
  /// The most the hold and the leveling together add to a knee [rad], in [0, 30°].
  double max_knee_rad = 12.0 * robot::kDegToRad;
  /// A touchdown with the knee more than this above the map's target [rad] is early: it raises the
  /// lift (below). In (0, 30°].
  double early_above_rad = 2.0 * robot::kDegToRad;
  /// How much an early touchdown raises the top of every knee's lift [rad]; 0 turns it off. The
  /// lift's top plus this stays within the knee's range (ControllerConfig's validate).
  double raise_lift_rad = 10.0 * robot::kDegToRad;
  /// How fast the raise fades [share of it per second], in (0, 10].
  double raise_fade_per_s = 0.1;

  constexpr bool enabled() const { return hold_above_rad > 0.0 || level_gain_per_s > 0.0 || raise_lift_rad > 0.0; }
  /// Every reflex off, the limits and thresholds at their defaults.
  static constexpr ReflexConfig off() {
    ReflexConfig r;
    r.level_gain_per_s = 0.0;
    r.raise_lift_rad = 0.0;
    return r;
  }
};

/// What one reflex update reads: per leg the foot contact, the measured knee angle and the map's
/// knee target without the leveling's shift and the hold (the oscillator's through the lift,
/// raised or not, clamped below at the knee's stop); the trunk's roll and pitch [rad].
template <Scalar T>
struct ReflexInputs {
  std::array<bool, robot::kNumLegs> contact{};
  std::array<T, robot::kNumLegs> knee_rad{};
  std::array<T, robot::kNumLegs> map_knee_rad{};
  T roll_rad{};
  T pitch_rad{};
};

template <Scalar T>
class Reflexes {
 public:
  /// `period_s`: the time between updates. `config` must have passed validate().
  Reflexes(const ReflexConfig& config, double period_s)
      : hold_above_(from_double<T>(config.hold_above_rad)),
        early_above_(from_double<T>(config.early_above_rad)),
        level_step_(from_double<T>(config.level_gain_per_s * period_s)),
        fade_step_(from_double<T>(config.raise_fade_per_s * period_s)),
        max_knee_(from_double<T>(config.max_knee_rad)),
        hold_on_(config.hold_above_rad > 0.0),
        raise_on_(config.raise_lift_rad > 0.0),
        level_on_(config.level_gain_per_s > 0.0),
        level_nose_up_(config.level_nose_up),
        // The integrated tilt is bounded where it alone bends the far side's knees by the most.
        roll_limit_(from_double<T>(config.max_knee_rad * robot::kFemurLength_m / (2.0 * kHipY_m))),
        pitch_limit_(from_double<T>(config.max_knee_rad * robot::kFemurLength_m / (2.0 * kHipX_m))) {}

  /// One update; true when any leg's offset or hold moved (the caller refolds its knee maps).
  /// Cost: a few comparisons and products per leg.
  bool update(const ReflexInputs<T>& in) {
    bool moved = false;
    if (level_on_) moved = level(in.roll_rad, in.pitch_rad);
    if (hold_on_ || raise_on_) moved = touchdowns(in) || moved;
    return moved;
  }

  /// Lets go of every hold and offset (the robot stopped walking); true if any was set.
  bool clear() {
    bool any = !(roll_ == T{}) || !(pitch_ == T{});
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) any = any || !(hold_[leg] == T{});
    any = any || !(raise_ == T{});
    roll_ = pitch_ = raise_ = T{};
    shift_ = hold_ = {};
    armed_ = {};
    last_map_ = {};
    return any;
  }

  /// Each knee's leveling offset [rad, ≥ 0]: the whole map of that knee moves up by it.
  const std::array<T, robot::kNumLegs>& shift_rad() const { return shift_; }
  /// Each knee's hold above its stop [rad, ≥ 0; 0 when not held]: the knee's lower clamp.
  const std::array<T, robot::kNumLegs>& hold_rad() const { return hold_; }
  /// How far the lift is raised, in [0, 1] of ReflexConfig::raise_lift_rad.
  T lift_raise() const { return raise_; }
  /// Touchdowns held so far.
  std::uint32_t holds() const { return holds_; }
  /// Early touchdowns so far (each raised the lift to its top).
  std::uint32_t early_touchdowns() const { return early_; }

 private:
  // The hips sit on the hexagon's vertices (robot.hpp): x = R·cos, y = R·sin of the mount angle.
  static constexpr math::SinCos<double> mount(std::size_t leg) { return math::sin_cos(robot::mount_angle_rad(leg)); }
  static constexpr double kHipX_m = robot::kTrunkOuterRadius_m * mount(0).cos;  // the farthest from the y axis
  static constexpr double kHipY_m = robot::kTrunkOuterRadius_m * mount(1).sin;  // ... from the x axis
  /// Per leg, the hip's height per radian of the integrated roll (`roll`) or pitch, over the femur:
  /// the knee angle that takes its foot up by that much (z = y·roll − x·pitch; roll > 0 lifts the
  /// left side, pitch > 0 lowers the front).
  static constexpr std::array<T, robot::kNumLegs> knee_per_rad(bool roll) {
    std::array<T, robot::kNumLegs> k{};
    for (std::size_t leg = 0; leg < robot::kNumLegs / 2; ++leg) {  // the left legs; the right ones mirror them
      const double lever_m = robot::kTrunkOuterRadius_m * (roll ? mount(leg).sin : -mount(leg).cos);
      k[leg] = from_double<T>(lever_m / robot::kFemurLength_m);
      k[robot::contralateral(leg)] = roll ? -k[leg] : k[leg];
    }
    return k;
  }
  static constexpr std::array<T, robot::kNumLegs> kRollToKnee = knee_per_rad(true);
  static constexpr std::array<T, robot::kNumLegs> kPitchToKnee = knee_per_rad(false);

  bool level(T roll_rad, T pitch_rad) {
    roll_ = clamp(roll_ + level_step_ * roll_rad, -roll_limit_, roll_limit_);
    pitch_ = clamp(pitch_ + level_step_ * pitch_rad, level_nose_up_ ? -pitch_limit_ : T{}, pitch_limit_);
    std::array<T, robot::kNumLegs> z;  // every entry written
    T lowest = lit<T>(1.0e3);
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      z[leg] = kRollToKnee[leg] * roll_ + kPitchToKnee[leg] * pitch_;
      lowest = z[leg] < lowest ? z[leg] : lowest;
    }
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) shift_[leg] = clamp(z[leg] - lowest, T{}, max_knee_);
    return true;
  }

  /// Judges each touchdown (a foot's first contact after its lift began): early ones are held or
  /// raise the lift. The raise fades first.
  bool touchdowns(const ReflexInputs<T>& in) {
    bool moved = false;
    if (raise_on_ && !(raise_ == T{})) {
      raise_ = raise_ < fade_step_ ? T{} : raise_ - fade_step_;
      moved = true;
    }
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const T map = in.map_knee_rad[leg];
      const bool rising = last_map_[leg] < map;
      last_map_[leg] = map;
      if (rising) {
        armed_[leg] = true;
        if (!(hold_[leg] == T{}) && !(map < hold_[leg])) {  // the lift has passed the held angle
          hold_[leg] = T{};
          moved = true;
        }
        continue;
      }
      if (!armed_[leg] || !in.contact[leg]) continue;
      armed_[leg] = false;  // this touchdown is judged, early or not
      const T landed = in.knee_rad[leg] - shift_[leg];  // the angle the map's own knee landed at
      if (hold_on_ && hold_above_ < landed - map) {
        hold_[leg] = clamp(landed, T{}, max_knee_ - shift_[leg]);
        ++holds_;
        moved = true;
      }
      if (raise_on_ && early_above_ < landed - map) {
        raise_ = lit<T>(1.0);
        ++early_;
        moved = true;
      }
    }
    return moved;
  }

  T hold_above_;
  T early_above_;
  T level_step_;
  T fade_step_;
  T max_knee_;
  bool hold_on_;
  bool raise_on_;
  bool level_on_;
  bool level_nose_up_;
  T roll_limit_;
  T pitch_limit_;
  T roll_{};   ///< integrated roll [rad]
  T pitch_{};  ///< integrated pitch [rad]
  T raise_{};  ///< the lift's raise, in [0, 1]
  std::array<T, robot::kNumLegs> shift_{};
  std::array<T, robot::kNumLegs> hold_{};
  std::array<T, robot::kNumLegs> last_map_{};
  std::array<bool, robot::kNumLegs> armed_{};
  std::uint32_t holds_ = 0;
  std::uint32_t early_ = 0;
};

}  // namespace boogie::core
