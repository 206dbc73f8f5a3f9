// The plant of Boogie (thesis ch. 5): trunk, 18 hinged segments, joint stops, servo model, foot
// contacts, terrain and gravity, and the sensors the robot carries (thesis 2.2), stepped by ODE
// or MuJoCo (PlantConfig::physics); nothing outside the plant knows which.
// Desktop only. Not thread-safe; one Plant per thread.
#pragma once

#include <array>
#include <memory>

#include <Eigen/Geometry>

#include "boogie/common/robot.hpp"
#include "boogie/plant/plant_config.hpp"

namespace boogie::plant {

using JointArray = std::array<double, robot::kNumJoints>;
using LegArray = std::array<double, robot::kNumLegs>;

/// Ground truth after a step. The sensor models (sensors.hpp) read from here.
struct PlantState {
  double t_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();          ///< trunk CG, world frame
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  ///< body to world
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();             ///< roll, pitch, yaw (Z-Y-X)
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();        ///< CG, world frame
  Eigen::Vector3d angular_rate_rad_s = Eigen::Vector3d::Zero();  ///< body frame
  Eigen::Vector3d specific_force_mps2 = Eigen::Vector3d::Zero(); ///< body frame, a − g (what an accelerometer reads)
  JointArray q_rad{};      ///< encoder angles
  JointArray qd_rad_s{};   ///< encoder rates
  JointArray tau_Nm{};     ///< torque the servo produces (command saturated to ±10 N·m)
  LegArray foot_force_N{}; ///< normal force on each foot
  std::array<bool, robot::kNumLegs> foot_contact{};
  bool trunk_contact = false;      ///< the trunk touches the ground (fallen)
  bool leg_contact = false;        ///< a coxa, femur or tibia touches it (the thesis' isdone; on terrain, a stumble)
  double max_penetration_m = 0.0;  ///< deepest contact of this step
};

class Plant {
 public:
  explicit Plant(const PlantConfig& config);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  /// Puts the trunk level at the origin with the legs at `q_rad` (forward kinematics), lowered
  /// until the lowest foot touches the ground without penetration (thesis 5.1); zero velocity.
  void reset(const JointArray& q_rad);

  /// One physics step of config.step_s with the servo torques `tau_cmd_Nm` (each saturated to
  /// ±10 N·m, non-finite commands counting as 0, then through the servo model: ServoConfig).
  void step(const JointArray& tau_cmd_Nm);

  const PlantState& state() const;
  const PlantConfig& config() const;

  /// Mass of the whole robot [kg] and its trunk [kg], from the engine's bodies.
  double total_mass_kg() const;
  double trunk_mass_kg() const;
  /// Inertia tensor of the trunk body about its CG, body frame [kg·m²].
  Eigen::Matrix3d trunk_inertia_kgm2() const;
  /// Ground height under (x, y) [m].
  double ground_height_m(double x_m, double y_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace boogie::plant
