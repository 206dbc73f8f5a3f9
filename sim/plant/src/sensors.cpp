#include "boogie/plant/sensors.hpp"

#include <cmath>

namespace boogie::plant {

SensorConfig SensorConfig::realistic(std::uint64_t seed) {
  SensorConfig c;
  c.attitude_rad = {0.2 * robot::kDegToRad, 0.0, 0.0};
  c.angular_rate_rad_s = {0.01, 0.0, 0.0};
  c.specific_force_mps2 = {0.05, 0.0, 0.0};
  c.joint_angle_rad = {0.0, 0.0, 2.0 * robot::kPi / 4096.0};
  c.joint_rate_rad_s = {0.02, 0.0, 0.0};
  c.joint_torque_Nm = {0.05, 0.0, 0.0};
  c.foot_force_N = {0.1, 0.0, 0.0};
  c.seed = seed;
  return c;
}

double Sensors::apply(const ChannelNoise& n, double truth) {
  double v = truth + n.bias;
  if (n.stddev > 0.0) v += n.stddev * normal_(rng_);
  if (n.quantum > 0.0) v = n.quantum * std::round(v / n.quantum);
  return v;
}

SensorReadings Sensors::read(const PlantState& s) {
  SensorReadings r;
  r.position_m = s.position_m;
  r.velocity_mps = s.velocity_mps;
  for (int k = 0; k < 3; ++k) {
    r.rpy_rad[k] = apply(config_.attitude_rad, s.rpy_rad[k]);
    r.angular_rate_rad_s[k] = apply(config_.angular_rate_rad_s, s.angular_rate_rad_s[k]);
    r.specific_force_mps2[k] = apply(config_.specific_force_mps2, s.specific_force_mps2[k]);
  }
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
    r.q_rad[i] = apply(config_.joint_angle_rad, s.q_rad[i]);
    r.qd_rad_s[i] = apply(config_.joint_rate_rad_s, s.qd_rad_s[i]);
    r.tau_Nm[i] = apply(config_.joint_torque_Nm, s.tau_Nm[i]);
  }
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    r.foot_force_N[leg] = apply(config_.foot_force_N, s.foot_force_N[leg]);
    r.foot_contact[leg] = r.foot_force_N[leg] > config_.contact_threshold_N;
  }
  return r;
}

}  // namespace boogie::plant
