// The robot's sensors (thesis 2.2) as they read the plant: an IMU at the trunk CG, 18 absolute
// encoders and 6 foot force sensors, each channel with optional bias, white noise and
// quantisation, all from one seeded generator (same seed, same readings).
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "boogie/plant/plant.hpp"

namespace boogie::plant {

/// reading = quantise(truth + bias + N(0, stddev²)); quantum 0 means none.
struct ChannelNoise {
  double stddev = 0.0;
  double bias = 0.0;
  double quantum = 0.0;
};

struct SensorConfig {
  ChannelNoise attitude_rad{};         ///< IMU roll, pitch, yaw
  ChannelNoise angular_rate_rad_s{};   ///< IMU body rates
  ChannelNoise specific_force_mps2{};  ///< IMU accelerometer
  ChannelNoise joint_angle_rad{};      ///< absolute encoders
  ChannelNoise joint_rate_rad_s{};
  ChannelNoise joint_torque_Nm{};
  ChannelNoise foot_force_N{};
  double contact_threshold_N = 0.5;    ///< a foot is in contact when its reading exceeds this
  std::uint64_t seed = 1;

  /// Plausible noise for the robot's parts: a MEMS IMU (0.2° attitude, 0.01 rad/s, 0.05 m/s²),
  /// 12-bit absolute encoders (0.088° steps), 0.05 N·m torque sensing, 0.1 N force sensing.
  static SensorConfig realistic(std::uint64_t seed);
};

/// What the robot's sensors report at one instant. Position and velocity are ground truth,
/// for the reward only (the robot has no sensor for them).
struct SensorReadings {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force_mps2 = Eigen::Vector3d::Zero();
  JointArray q_rad{};
  JointArray qd_rad_s{};
  JointArray tau_Nm{};
  LegArray foot_force_N{};
  std::array<bool, robot::kNumLegs> foot_contact{};
};

class Sensors {
 public:
  explicit Sensors(const SensorConfig& config) : config_(config), rng_(config.seed) {}
  SensorReadings read(const PlantState& s);

 private:
  double apply(const ChannelNoise& n, double truth);

  SensorConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace boogie::plant
