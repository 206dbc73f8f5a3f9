// Parameters of the plant, SI units. Defaults are the project's choices; each one that the
// thesis gives differently says so, and docs/ARCHITECTURE.md ("Plant") has the measurements.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "boogie/common/robot.hpp"
#include "boogie/plant/terrain.hpp"

namespace boogie::plant {

/// Parses "earth", "mars", "moon" (robot::k*Gravity_mps2) or a positive number [m/s²]; false otherwise.
bool parse_gravity(std::string_view text, double& gravity_mps2);

enum class FootShape : std::uint8_t {
  kHemisphere,  ///< one 0.008 m hemisphere (thesis fig. 5.7a, the default)
  kCross,       ///< five 0.002 m hemispheres in a cross (fig. 5.7b)
};

/// Which engine steps the robot (docs/ARCHITECTURE.md, "Two physics engines"). Both build it from
/// this config; nothing outside the plant knows which one runs.
enum class Physics : std::uint8_t {
  kOde,     ///< ODE's dWorldStep in maximal coordinates: the default and the reference
  kMujoco,  ///< MuJoCo 2.2 in generalised coordinates: the second opinion, and the fast one
};

/// "ode" or "mujoco"; false for anything else.
bool parse_physics(std::string_view text, Physics& physics);
/// "ode" or "mujoco".
const char* physics_name(Physics physics);

enum class Stepper : std::uint8_t {
  kWorldStep,  ///< dWorldStep: exact LCP; the reference (correct for this robot)
  kQuickStep,  ///< dWorldQuickStep: iterative; measured wrong here (feet never lift). ODE only
};

struct ContactConfig {
  double stiffness_N_per_m = 1e6;  ///< thesis table 5.3
  /// Near critical for one foot carrying a third of the robot (2√(k·m) ≈ 1.9e3 N·s/m). The
  /// thesis' 1e6 N·s/m gives ERP ≈ 0.001 at 1 ms: feet sink and creep (measured, see docs).
  double damping_Ns_per_m = 2000.0;
  /// ODE has one Coulomb coefficient: the dynamic 0.9 of table 5.3, not the static 1.0, so that
  /// sliding feet are never given more grip than the thesis' model had.
  double friction = 0.9;
};

struct JointStopConfig {
  /// Table 5.1: 350 N·m/deg and 35 N·m·s/deg, as ODE stop ERP/CFM (an implicit spring-damper,
  /// so it is stable at any step and a joint cannot tunnel through its stop).
  double stiffness_Nm_per_rad = 350.0 * 57.29577951308232;
  double damping_Nms_per_rad = 35.0 * 57.29577951308232;
  double transition_width_rad = 2.0 * 0.017453292519943295;  ///< table 5.1's 2°
};

/// The servo as a geared motor: the firmware's command is the torque at the joint, saturated to
/// ±10 N·m; the gearbox adds reflected rotor inertia and viscous friction at the joint
/// (docs/ARCHITECTURE.md, "Servo model", justifies the numbers). By default an ideal torque
/// source; `xm540(volts)` is a real one (ROBOTIS XM540-W270): its torque falls with speed, it has
/// backlash, and every real servo answers a little late.
struct ServoConfig {
  double reflected_inertia_kgm2 = 5e-3;      ///< J_rotor·N²: 2e-6 kg·m² rotor, 50:1 gear
  double viscous_friction_Nms_per_rad = 0.05;
  /// A DC motor's line: at joint rate ω the torque lies in [−τs·(1 + ω/ω0), τs·(1 − ω/ω0)],
  /// within ±τs (the current limit), τs = stall_torque_Nm · strength. Infinite ω0: no curve.
  double stall_torque_Nm = robot::kServoTorqueLimit_Nm;
  double no_load_speed_rad_s = kNoCurve;
  double strength = 1.0;          ///< τs × this: a weaker or stronger unit (randomised ±15 %)
  double deadband_Nm = 0.0;       ///< commands smaller than this give no torque
  /// Free play of the gears: when the torque reverses, none reaches the joint until the motor
  /// has crossed the gap (at its no-load speed, or in one step without a curve).
  double backlash_rad = 0.0;
  /// From the tick's command to the torque at the joint, the bus and the servo together: the
  /// plant applies the command of this long ago (rounded to its steps; at most kMaxLatency_s).
  double latency_s = 0.0;

  static constexpr double kNoCurve = 1e300;
  static constexpr double kMaxLatency_s = 0.05;
  /// The motor of the XM540-W270 at `volts` in [11.1, 14.8] (its e-manual: 10.0 N·m and 2.93 rad/s
  /// at 11.1 V, 12.9 N·m and 3.87 rad/s at 14.8 V, linear between; 0.25° backlash) in place of
  /// this one's; the gearbox, strength, deadband and latency stay. The firmware's ±10 N·m clamp
  /// stays too: above 11.1 V the curve only binds at speed.
  void use_xm540(double volts);
  /// A default servo with the XM540's motor.
  static ServoConfig xm540(double volts) {
    ServoConfig s;
    s.use_xm540(volts);
    return s;
  }
};

/// A shove on the trunk: a horizontal force for a moment (a rock, a gust, a bump).
struct Push {
  double t_s = 0.0;         ///< when it starts
  double duration_s = 0.1;
  double force_x_N = 0.0;   ///< world frame
  double force_y_N = 0.0;
};

struct PlantConfig {
  Physics physics = Physics::kOde;
  double gravity_mps2 = robot::kEarthGravity_mps2;
  double step_s = 0.001;  ///< physics step; the walk loop runs `substeps` of it per control tick
  Stepper stepper = Stepper::kWorldStep;
  int quick_step_iterations = 50;
  FootShape foot = FootShape::kHemisphere;
  ContactConfig contact{};
  JointStopConfig stops{};
  ServoConfig servo{};
  TerrainConfig terrain{};
  /// Every body's mass and inertia times this (1: the geometry's aluminium; domain randomisation).
  double mass_scale = 1.0;
  /// A load on the trunk as a fraction of the robot's own mass, spread like the trunk (its CG,
  /// its inertia's shape).
  double payload_fraction = 0.0;
  std::vector<Push> pushes;
};

}  // namespace boogie::plant
