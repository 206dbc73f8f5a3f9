// Sensor models: ideal by default, seeded noise with the configured statistics, quantisation.
#include <cmath>

#include <gtest/gtest.h>

#include "boogie/plant/sensors.hpp"

namespace boogie::plant {
namespace {

PlantState some_state() {
  PlantState s;
  s.rpy_rad = {0.1, -0.2, 0.3};
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) s.q_rad[i] = 0.01 * static_cast<double>(i) - 0.05;
  s.foot_force_N = {5.0, 0.0, 0.3, 7.0, 0.0, 2.0};
  return s;
}

TEST(Sensors, IdealByDefault) {
  Sensors sensors(SensorConfig{});
  const PlantState s = some_state();
  const SensorReadings r = sensors.read(s);
  EXPECT_EQ(r.q_rad, s.q_rad);
  EXPECT_EQ(r.rpy_rad, s.rpy_rad);
  EXPECT_EQ(r.foot_force_N, s.foot_force_N);
  // Contact is the force reading over the threshold (0.5 N).
  EXPECT_TRUE(r.foot_contact[0]);
  EXPECT_FALSE(r.foot_contact[2]);
}

TEST(Sensors, NoiseHasTheConfiguredBiasAndSpread) {
  SensorConfig c;
  c.joint_rate_rad_s = {0.02, 0.005, 0.0};
  Sensors sensors(c);
  const PlantState s = some_state();
  double sum = 0.0;
  double sum_sq = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double e = sensors.read(s).qd_rad_s[3] - s.qd_rad_s[3];
    sum += e;
    sum_sq += e * e;
  }
  const double mean = sum / n;
  const double stddev = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.005, 4.0 * 0.02 / std::sqrt(n));
  EXPECT_NEAR(stddev, 0.02, 0.02 * 0.03);
}

TEST(Sensors, QuantisationRoundsToTheStep) {
  SensorConfig c;
  c.joint_angle_rad.quantum = 2.0 * robot::kPi / 4096.0;
  Sensors sensors(c);
  const SensorReadings r = sensors.read(some_state());
  for (double q : r.q_rad) {
    const double steps = q / c.joint_angle_rad.quantum;
    EXPECT_NEAR(steps, std::round(steps), 1e-9);
  }
}

TEST(Sensors, TheSameSeedGivesTheSameReadings) {
  const PlantState s = some_state();
  Sensors a(SensorConfig::realistic(5));
  Sensors b(SensorConfig::realistic(5));
  Sensors c(SensorConfig::realistic(6));
  const SensorReadings ra = a.read(s);
  EXPECT_EQ(ra.qd_rad_s, b.read(s).qd_rad_s);
  EXPECT_NE(ra.qd_rad_s, c.read(s).qd_rad_s);
}

}  // namespace
}  // namespace boogie::plant
