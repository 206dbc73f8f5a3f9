// Boogie as a MuJoCo 2.2 model (MJCF), the physics peer of the ODE plant in the benchmarks: the
// same bodies, masses, joint axes and ranges, reflected rotor inertia (MuJoCo's joint armature),
// viscous friction, sphere feet and ground friction, written from the constants that define the
// ODE plant (common/robot.hpp, common/kinematics.hpp, plant_config.hpp), so the two cannot drift.
// Bodies are placed in the zero pose (every joint angle 0), world-aligned, as the ODE plant builds.
#pragma once

#include <array>
#include <cstddef>
#include <string>

#include "boogie/plant/plant_config.hpp"

struct mjModel_;
struct mjData_;

namespace boogie::bench {

/// The MJCF text of the robot on flat ground, stepped every `config.step_s`.
std::string mujoco_model_xml(const plant::PlantConfig& config);

/// The MuJoCo model loaded and placed as the ODE plant places the robot: joint angles `q_rad`,
/// trunk level with its CG at `trunk_z_m` (take it from plant::Plant::reset for the same pose).
class MujocoRobot {
 public:
  MujocoRobot(const plant::PlantConfig& config, const std::array<double, 18>& q_rad, double trunk_z_m);
  ~MujocoRobot();
  MujocoRobot(const MujocoRobot&) = delete;
  MujocoRobot& operator=(const MujocoRobot&) = delete;

  /// One step with joint torques `tau_Nm` (clamped to ±10 N·m by the actuators).
  void step(const std::array<double, 18>& tau_Nm);
  double q_rad(std::size_t joint) const;
  double qd_rad_s(std::size_t joint) const;
  /// The trunk's CG [m, world].
  std::array<double, 3> trunk_position_m() const;
  /// The model's total mass [kg].
  double total_mass_kg() const;

 private:
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
};

}  // namespace boogie::bench
