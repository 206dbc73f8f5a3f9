// The servo model, the payload and the pushes (plant_config.hpp): what the plant does with a
// command, measured on what it applied (state().tau_Nm) and on how the joints moved.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "boogie/common/robot.hpp"
#include "boogie/plant/plant.hpp"

namespace boogie::plant {
namespace {

JointArray standing_pose() {
  JointArray q{};
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    q[leg * 3 + 1] = 10.0 * robot::kDegToRad;
    q[leg * 3 + 2] = -90.0 * robot::kDegToRad;
  }
  return q;
}

/// Leg 1's knee driven up at full torque from the standing pose while the other joints hold the
/// pose: the fastest it turned before its stop.
double fastest_knee_rad_s(const ServoConfig& servo) {
  PlantConfig config;
  config.servo = servo;
  Plant plant(config);
  const JointArray q0 = standing_pose();
  plant.reset(q0);
  double fastest = 0.0;
  for (int n = 0; n < 300; ++n) {
    JointArray tau{};
    for (std::size_t j = 0; j < tau.size(); ++j) {
      tau[j] = std::clamp(80.0 * (q0[j] - plant.state().q_rad[j]) - 2.5 * plant.state().qd_rad_s[j], -10.0, 10.0);
    }
    tau[1] = 10.0;
    plant.step(tau);
    if (plant.state().q_rad[1] < robot::kKneeRange.max_rad - 0.02) fastest = std::max(fastest, plant.state().qd_rad_s[1]);
  }
  return fastest;
}

TEST(Servo, ARealServoNeverOutrunsItsNoLoadSpeedAnIdealOneDoes) {
  const ServoConfig real = ServoConfig::xm540(12.0);
  EXPECT_NEAR(real.no_load_speed_rad_s, 2.93 + (12.0 - 11.1) / 3.7 * (3.87 - 2.93), 1e-12);
  EXPECT_NEAR(real.stall_torque_Nm, 10.0 + (12.0 - 11.1) / 3.7 * 2.9, 1e-12);
  const double ideal = fastest_knee_rad_s(ServoConfig{});
  const double xm540 = fastest_knee_rad_s(real);
  std::printf("[figure] a knee at full torque up to its stop: ideal %.2f rad/s, XM540 at 12 V %.3f rad/s (no-load %.3f)\n", ideal, xm540,
              real.no_load_speed_rad_s);
  EXPECT_GT(ideal, 2.0 * real.no_load_speed_rad_s);
  EXPECT_LE(xm540, real.no_load_speed_rad_s * 1.01);
  EXPECT_GT(xm540, real.no_load_speed_rad_s * 0.8);  // it does get near it
}

TEST(Servo, WeakerDeadbandedAndLateServosApplyWhatTheyShould) {
  PlantConfig config;
  config.servo.strength = 0.8;
  config.servo.deadband_Nm = 0.3;
  config.servo.latency_s = 0.005;
  Plant plant(config);
  plant.reset(standing_pose());
  JointArray tau{};
  const std::size_t knee = 1;
  for (int n = 0; n < 12; ++n) {
    tau[knee] = n >= 2 ? 9.5 : 0.0;  // a step at n = 2
    tau[4] = 0.25;                   // under the deadband
    tau[7] = -0.35;                  // over it
    plant.step(tau);
    const double applied = plant.state().tau_Nm[knee];
    if (n < 2 + 5) EXPECT_EQ(applied, 0.0) << n;  // the command of 5 ms ago: none yet
    else EXPECT_DOUBLE_EQ(applied, 8.0) << n;     // 0.8 x 10 N.m at most
    if (n >= 5) {
      EXPECT_EQ(plant.state().tau_Nm[4], 0.0);
      EXPECT_DOUBLE_EQ(plant.state().tau_Nm[7], -0.35);
    }
  }
  config.servo.latency_s = 0.06;
  EXPECT_THROW(Plant{config}, std::invalid_argument);
}

TEST(Servo, BacklashHoldsBackTheTorqueWhileTheGapIsCrossed) {
  PlantConfig config;
  config.servo = ServoConfig::xm540(12.0);
  Plant plant(config);
  plant.reset(standing_pose());
  // Crossing the 0.25 deg gap at the no-load speed takes 0.00436 / 3.16 s: two 1 ms steps.
  const double crossing_s = config.servo.backlash_rad / config.servo.no_load_speed_rad_s;
  int held_back = 0;
  JointArray tau{};
  for (int n = 0; n < 40; ++n) {
    tau[0] = n < 20 ? 1.0 : -1.0;  // the hip's torque reverses at n = 20
    plant.step(tau);
    if (plant.state().tau_Nm[0] == 0.0) {
      ++held_back;
      EXPECT_TRUE(n < 3 || (n >= 20 && n < 23)) << n;  // from the middle of the gap at the start, and after the reversal
    }
  }
  EXPECT_EQ(held_back, static_cast<int>(std::floor(0.5 * crossing_s / config.step_s)) + static_cast<int>(std::floor(crossing_s / config.step_s)));
}

TEST(Plant, APayloadIsMassOnTheTrunkAndAPushShovesIt) {
  PlantConfig base;
  const Plant light(base);
  PlantConfig loaded = base;
  loaded.payload_fraction = 0.5;
  const Plant heavy(loaded);
  EXPECT_NEAR(heavy.total_mass_kg(), 1.5 * light.total_mass_kg(), 1e-9);
  EXPECT_NEAR(heavy.trunk_mass_kg() - light.trunk_mass_kg(), 0.5 * light.total_mass_kg(), 1e-9);
  // Its inertia keeps the trunk's shape: each axis scales as the mass.
  const double scale = heavy.trunk_mass_kg() / light.trunk_mass_kg();
  EXPECT_NEAR(heavy.trunk_inertia_kgm2()(0, 0), scale * light.trunk_inertia_kgm2()(0, 0), 1e-12);
  EXPECT_NEAR(heavy.trunk_inertia_kgm2()(2, 2), scale * light.trunk_inertia_kgm2()(2, 2), 1e-12);

  PlantConfig pushed = base;
  pushed.pushes.push_back({0.1, 0.1, 0.0, 20.0});
  for (const PlantConfig& c : {base, pushed}) {
    Plant plant(c);
    plant.reset(standing_pose());
    double vy_max = 0.0;
    for (int n = 0; n < 300; ++n) {
      plant.step({});
      vy_max = std::max(vy_max, plant.state().velocity_mps.y());
    }
    if (c.pushes.empty()) EXPECT_LT(vy_max, 1e-3);
    else EXPECT_GT(vy_max, 0.05) << "20 N for 0.1 s on a 2.8 kg robot (0.7 m/s without grip)";
  }
}

}  // namespace
}  // namespace boogie::plant
