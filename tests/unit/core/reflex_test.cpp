// The knee reflexes: the leveling bends the high side's knees and only theirs, the hold keeps a
// knee that landed early where it landed until the next lift passes it, an early touchdown raises
// every knee's lift and the raise fades, and the controller folds them into the knee targets it
// commands.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "boogie/core/controller.hpp"
#include "boogie/core/reflex.hpp"

namespace boogie::core {
namespace {

constexpr double kPeriod_s = 0.004;  // the default CPG step
constexpr double kDeg = robot::kDegToRad;

ReflexConfig level_only(bool nose_up = false) {
  ReflexConfig r = ReflexConfig::off();
  r.level_gain_per_s = 3.0;
  r.level_nose_up = nose_up;
  return r;
}
ReflexConfig hold_only() {
  ReflexConfig r = ReflexConfig::off();
  r.hold_above_rad = 3.0 * kDeg;
  return r;
}
ReflexConfig raise_only() {
  ReflexConfig r = ReflexConfig::off();
  r.raise_lift_rad = 10.0 * kDeg;  // early_above_rad 2°, raise_fade_per_s 0.1: the defaults
  return r;
}

/// `updates` updates with the trunk held at (roll, pitch), no foot moving.
Reflexes<double> tilted(const ReflexConfig& c, double roll_rad, double pitch_rad, int updates) {
  Reflexes<double> r(c, kPeriod_s);
  ReflexInputs<double> in;
  in.roll_rad = roll_rad;
  in.pitch_rad = pitch_rad;
  for (int n = 0; n < updates; ++n) r.update(in);
  return r;
}

TEST(Reflexes, LevelingBendsTheKneesOfTheHighSideOnly) {
  // Left side up by 5° for 0.2 s: the integrated roll 3/s · 0.2 s · 5° = 3° lowers the left hips
  // (the middle one's knee by 7.5°, within the 12°).
  const Reflexes<double> r = tilted(level_only(), 5.0 * kDeg, 0.0, 50);
  const auto& s = r.shift_rad();
  const double femur = robot::kFemurLength_m;
  const double roll = 3.0 * 0.2 * 5.0 * kDeg;
  // Hip heights y·roll over the femur, relative to the lowest (the right middle leg, y = −R).
  EXPECT_NEAR(s[1], 2.0 * robot::kTrunkOuterRadius_m * roll / femur, 1e-9);  // left middle: the highest
  EXPECT_NEAR(s[0], 1.5 * robot::kTrunkOuterRadius_m * roll / femur, 1e-9);
  EXPECT_NEAR(s[2], s[0], 1e-12);
  EXPECT_NEAR(s[3], 0.5 * robot::kTrunkOuterRadius_m * roll / femur, 1e-9);
  EXPECT_EQ(s[4], 0.0);
  for (double v : s) EXPECT_GE(v, 0.0);
}

TEST(Reflexes, NoseDownBendsTheRearKneesNoseUpOnlyWhenAsked) {
  const auto down = tilted(level_only(), 0.0, 5.0 * kDeg, 100).shift_rad();  // pitch > 0: the front is low
  EXPECT_GT(down[2], 1.0 * kDeg);
  EXPECT_NEAR(down[3], down[2], 1e-12);
  EXPECT_EQ(down[0], 0.0);
  EXPECT_EQ(down[5], 0.0);
  EXPECT_NEAR(down[1], 0.5 * down[2], 1e-12);  // the middle hips sit halfway
  const auto up = tilted(level_only(), 0.0, -5.0 * kDeg, 100).shift_rad();
  for (double v : up) EXPECT_EQ(v, 0.0);
  const auto asked = tilted(level_only(true), 0.0, -5.0 * kDeg, 100).shift_rad();
  EXPECT_GT(asked[0], 1.0 * kDeg);
  EXPECT_EQ(asked[2], 0.0);
}

TEST(Reflexes, LevelingNeverBendsAKneePastItsLimit) {
  const Reflexes<double> r = tilted(level_only(), 30.0 * kDeg, 30.0 * kDeg, 100000);
  const double most = *std::max_element(r.shift_rad().begin(), r.shift_rad().end());
  EXPECT_LE(most, 12.0 * kDeg + 1e-12);
  EXPECT_GT(most, 11.0 * kDeg);
}

/// One leg's knee over a lift: the map's target rising to 14° and falling back to its 0° stop.
struct Lift {
  explicit Lift(const ReflexConfig& c = hold_only()) : reflex(c, kPeriod_s) {}
  Reflexes<double> reflex;
  ReflexInputs<double> in{};
  void step(double map_rad, double knee_rad, bool contact) {
    in.map_knee_rad[0] = map_rad;
    in.knee_rad[0] = knee_rad;
    in.contact[0] = contact;
    reflex.update(in);
  }
};

TEST(Reflexes, AnEarlyTouchdownIsHeldWhereItLandedUntilTheNextLiftPassesIt) {
  Lift l;
  for (double m : {2.0, 8.0, 14.0}) l.step(m * kDeg, m * kDeg, false);  // lifting
  l.step(10.0 * kDeg, 12.0 * kDeg, false);                            // coming down, in the air
  l.step(4.0 * kDeg, 9.0 * kDeg, true);                               // lands 5° above the map: early
  EXPECT_NEAR(l.reflex.hold_rad()[0], 9.0 * kDeg, 1e-12);
  EXPECT_EQ(l.reflex.holds(), 1U);
  l.step(0.0, 9.0 * kDeg, true);  // stance: held
  EXPECT_NEAR(l.reflex.hold_rad()[0], 9.0 * kDeg, 1e-12);
  l.step(3.0 * kDeg, 9.0 * kDeg, true);  // the next lift, still below the held angle: held
  EXPECT_NEAR(l.reflex.hold_rad()[0], 9.0 * kDeg, 1e-12);
  l.step(10.0 * kDeg, 10.0 * kDeg, false);  // past it: let go
  EXPECT_EQ(l.reflex.hold_rad()[0], 0.0);
}

TEST(Reflexes, ATouchdownOnTimeIsNotHeld) {
  Lift l;
  for (double m : {2.0, 8.0, 14.0, 8.0}) l.step(m * kDeg, m * kDeg, false);
  l.step(0.0, 2.0 * kDeg, true);  // 2° above the map: within the 3°
  EXPECT_EQ(l.reflex.hold_rad()[0], 0.0);
  l.step(0.0, 9.0 * kDeg, true);  // the same touchdown, judged once: not held later
  EXPECT_EQ(l.reflex.hold_rad()[0], 0.0);
  EXPECT_EQ(l.reflex.holds(), 0U);
}

TEST(Reflexes, AnEarlyTouchdownRaisesTheLiftWhichFadesOverTenSeconds) {
  Lift l(raise_only());
  for (double m : {2.0, 8.0, 14.0, 8.0}) l.step(m * kDeg, m * kDeg, false);
  l.step(0.0, 1.5 * kDeg, true);  // 1.5° above the map: on time
  EXPECT_EQ(l.reflex.lift_raise(), 0.0);
  EXPECT_EQ(l.reflex.early_touchdowns(), 0U);
  EXPECT_EQ(l.reflex.hold_rad()[0], 0.0);  // the raise holds nothing
  for (double m : {2.0, 8.0, 14.0, 8.0}) l.step(m * kDeg, m * kDeg, false);
  l.step(4.0 * kDeg, 9.0 * kDeg, true);  // 5° above: early
  EXPECT_EQ(l.reflex.lift_raise(), 1.0);
  EXPECT_EQ(l.reflex.early_touchdowns(), 1U);
  EXPECT_EQ(l.reflex.hold_rad()[0], 0.0);
  for (int n = 0; n < 1250; ++n) l.step(0.0, 9.0 * kDeg, true);  // 5 s of stance: judged once, fading
  EXPECT_EQ(l.reflex.early_touchdowns(), 1U);
  EXPECT_NEAR(l.reflex.lift_raise(), 0.5, 1e-9);
  for (int n = 0; n < 1251; ++n) l.step(0.0, 0.0, true);  // one more for the sum of 2500 steps' rounding
  EXPECT_EQ(l.reflex.lift_raise(), 0.0);
  EXPECT_FALSE(l.reflex.clear());  // nothing left to let go
}

/// The lowest and highest knee target of each leg over the second of `seconds` of the default
/// controller's tripod, the trunk rolled left side up by `roll_rad` as the firmware feels it.
struct KneeRange {
  std::array<double, robot::kNumLegs> lo;
  std::array<double, robot::kNumLegs> hi;
  std::array<double, robot::kNumLegs> hip_hi;
};
KneeRange knee_range(double roll_rad, bool walking) {
  Controller<double> c(ControllerConfig{}, Gait::kTripod);
  JointSensors<double> joints{};
  const std::array<bool, robot::kNumLegs> contact{};
  const std::array<double, 3> rpy{roll_rad, 0.0, 0.0};
  KneeRange r;
  r.lo.fill(1.0);
  r.hi.fill(-1.0);
  r.hip_hi.fill(-1.0);
  for (int n = 0; n < 3000; ++n) {  // 2 s for the shift to reach its 12° limit, then a whole cycle
    c.feel({walking, &joints.q_rad, &contact, &rpy});
    const auto& q = c.tick(joints, CpgInput<double>{}).q_ref_rad;
    if (n < 2000) continue;
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const double k = q[robot::joint_index(leg, robot::Joint::kKnee)];
      r.lo[leg] = std::min(r.lo[leg], k);
      r.hi[leg] = std::max(r.hi[leg], k);
      r.hip_hi[leg] = std::max(r.hip_hi[leg], q[robot::joint_index(leg, robot::Joint::kHip)]);
    }
  }
  return r;
}

TEST(Reflexes, TheControllerRaisesTheHighSidesKneeTargetsLiftAndAll) {
  const KneeRange level = knee_range(0.0, true);
  const KneeRange rolled = knee_range(10.0 * kDeg, true);
  const KneeRange idle = knee_range(10.0 * kDeg, false);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    EXPECT_EQ(rolled.hip_hi[leg], level.hip_hi[leg]) << "leg " << leg;  // the hips are untouched
    EXPECT_EQ(idle.lo[leg], level.lo[leg]) << "leg " << leg;            // not walking: no reflex
    EXPECT_EQ(idle.hi[leg], level.hi[leg]) << "leg " << leg;
  }
  // The highest hip's knee at the limit, in stance and at the top of its lift; the lowest unbent.
  EXPECT_NEAR(rolled.lo[1] - level.lo[1], 12.0 * kDeg, 1e-9);
  EXPECT_NEAR(rolled.hi[1] - level.hi[1], 12.0 * kDeg, 1e-6);
  EXPECT_NEAR(rolled.lo[4], level.lo[4], 1e-12);
  EXPECT_NEAR(rolled.hi[4], level.hi[4], 1e-12);
}

/// The highest knee target of leg 1 over the cycle after 1 s of the tripod. Each foot is felt on
/// the ground once its knee's target comes down below 3°, its knee measured at `knee_rad` (from
/// 5° it lands more than 2° above the map's: early).
double highest_knee_target(const ReflexConfig& reflex, double knee_rad) {
  ControllerConfig config{};
  config.reflex = reflex;
  Controller<double> c(config, Gait::kTripod);
  JointSensors<double> joints{};
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) joints.q_rad[robot::joint_index(leg, robot::Joint::kKnee)] = knee_rad;
  std::array<bool, robot::kNumLegs> contact{};
  const std::array<double, 3> rpy{};
  double hi = -1.0;
  for (int n = 0; n < 2000; ++n) {
    if (c.reflex_due()) c.feel({true, &joints.q_rad, &contact, &rpy});
    const auto& q = c.tick(joints, CpgInput<double>{}).q_ref_rad;
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) contact[leg] = q[robot::joint_index(leg, robot::Joint::kKnee)] < 3.0 * kDeg;
    if (n >= 1000) hi = std::max(hi, q[robot::joint_index(0, robot::Joint::kKnee)]);
  }
  return hi;
}

TEST(Reflexes, TheControllerRaisesEveryLiftAfterAnEarlyTouchdown) {
  const ReflexConfig off = ReflexConfig::off();
  const double plain = highest_knee_target(off, 0.0);
  EXPECT_NEAR(plain, 14.0 * kDeg, 0.5 * kDeg);  // the map's lift
  EXPECT_EQ(highest_knee_target(raise_only(), 0.0), plain);  // every touchdown on time: no raise
  // Knees felt 8° up at every touchdown: each is early, the raise stays near its top. The lift
  // tops out 10° higher, less the fade since the last touchdown (under 0.1 of it in a cycle).
  const double raised = highest_knee_target(raise_only(), 8.0 * kDeg);
  EXPECT_GT(raised - plain, 9.0 * kDeg);
  EXPECT_LE(raised - plain, 10.0 * kDeg + 1e-9);
  EXPECT_EQ(highest_knee_target(off, 8.0 * kDeg), plain);  // without the reflex the feel moves nothing
}

TEST(Reflexes, ThesisPresetHasNoneAndValidateNamesABadOne) {
  EXPECT_FALSE(ControllerConfig::thesis().reflex.enabled());
  EXPECT_TRUE(ControllerConfig{}.reflex.enabled());
  ControllerConfig c{};
  c.reflex.max_knee_rad = 40.0 * kDeg;
  EXPECT_EQ(validate(c), ConfigError::kReflex);
  c = ControllerConfig{};
  c.reflex.level_gain_per_s = -1.0;
  EXPECT_EQ(validate(c), ConfigError::kReflex);
  c = ControllerConfig{};
  c.reflex.raise_lift_rad = robot::kKneeRange.max_rad - c.step.knee_lift_rad;  // the lift's top at the knee's stop
  EXPECT_EQ(validate(c), ConfigError::kOk);
  c.reflex.raise_lift_rad += 1.0 * kDeg;  // past it
  EXPECT_EQ(validate(c), ConfigError::kReflex);
  c = ControllerConfig{};
  c.reflex.early_above_rad = 0.0;
  EXPECT_EQ(validate(c), ConfigError::kReflex);
  c = ControllerConfig{};
  c.reflex.raise_fade_per_s = 0.0;
  EXPECT_EQ(validate(c), ConfigError::kReflex);
  const ControllerConfig moon = for_gravity(ControllerConfig{}, robot::kMoonGravity_mps2);
  EXPECT_NEAR(moon.reflex.level_gain_per_s, 3.0 * std::sqrt(robot::kMoonGravity_mps2 / robot::kEarthGravity_mps2), 1e-12);
  EXPECT_NEAR(moon.reflex.raise_fade_per_s, 0.1 * std::sqrt(robot::kMoonGravity_mps2 / robot::kEarthGravity_mps2), 1e-12);
}

}  // namespace
}  // namespace boogie::core
