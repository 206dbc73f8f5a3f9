// What a physics engine does for the plant (plant.hpp): it holds the robot's bodies, joints,
// joint stops, geared rotors and contacts with the ground, places them, steps them under the
// joint torques the servo model gave, and reads back the raw state. The servo model, the
// latency, the pushes' timing and the sensors' derived quantities stay in the plant, so both
// engines share them. Private to sim/plant.
#pragma once

#include <memory>

#include <Eigen/Geometry>

#include "boogie/plant/plant.hpp"

namespace boogie::plant {

/// The state an engine reads after a step, before the plant derives attitude angles, body rates
/// and the accelerometer's specific force from it.
struct EngineState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();          ///< trunk CG, world frame
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  ///< body to world
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();        ///< trunk CG, world frame
  Eigen::Vector3d angular_rate_world_rad_s = Eigen::Vector3d::Zero();
  JointArray q_rad{};
  JointArray qd_rad_s{};
  LegArray foot_force_N{};  ///< normal force on each foot
  bool trunk_contact = false;
  bool leg_contact = false;
  double max_penetration_m = 0.0;
};

/// The trunk, a regular hexagonal prism of aluminium (thesis table 5.2): its mass and principal
/// inertia about its CG, before any payload. Both engines build it from here.
struct TrunkBody {
  double mass_kg;
  double ixx_kgm2;  ///< about a diameter (= iyy): m·((5/24)R² + h²/12)
  double izz_kgm2;  ///< about its axis: m·(5/12)R²
};
TrunkBody trunk_body(const PlantConfig& config);
/// The same prism's inertia for a mass of `mass_kg` (a payload spread like the trunk).
TrunkBody trunk_body_of_mass(double mass_kg);
/// The whole robot's mass before any payload: the trunk and 18 solid cylinders (feet massless).
double robot_mass_kg(const PlantConfig& config);

class Engine {
 public:
  virtual ~Engine() = default;
  /// Puts every body where the joint angles `q_rad` say, the trunk level with its CG at `base_m`,
  /// all at rest, no contact in force.
  virtual void place(const JointArray& q_rad, const Eigen::Vector3d& base_m) = 0;
  /// One step of the config's step_s: `tau_Nm` at each joint (the servo's torque less its viscous
  /// friction), `trunk_force_N` on the trunk's CG (world frame, a push).
  virtual void step(const JointArray& tau_Nm, const Eigen::Vector3d& trunk_force_N) = 0;
  virtual void read(EngineState& out) const = 0;
  virtual double total_mass_kg() const = 0;
  virtual double trunk_mass_kg() const = 0;
  virtual Eigen::Matrix3d trunk_inertia_kgm2() const = 0;
};

/// dWorldStep (or dWorldQuickStep) on ODE's bodies: ode_engine.cpp.
std::unique_ptr<Engine> make_ode_engine(const PlantConfig& config, const Terrain& terrain);
/// MuJoCo's Euler step in generalised coordinates: mujoco_engine.cpp.
std::unique_ptr<Engine> make_mujoco_engine(const PlantConfig& config, const Terrain& terrain);

}  // namespace boogie::plant
