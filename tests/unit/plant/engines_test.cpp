// The two engines of the plant (PlantConfig::physics) hold the same robot: the same mass, and
// standing under the same PD from the same pose the MuJoCo plant settles where the ODE one does;
// the heightfield MuJoCo keeps is the terrain the ODE one samples.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "boogie/common/robot.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/plant/plant.hpp"

namespace boogie::plant {
namespace {

PlantConfig with(Physics physics, PlantConfig c = {}) {
  c.physics = physics;
  return c;
}

JointArray standing_pose() {
  const core::Controller<double> controller(core::ControllerConfig{}, core::Gait::kTripod);
  JointArray q0{};
  for (std::size_t i = 0; i < q0.size(); ++i) q0[i] = controller.output().q_ref_rad[i];
  return q0;
}

/// 2 s under the benchmarks' PD holding `q0`.
void stand(Plant& plant, const JointArray& q0) {
  plant.reset(q0);
  JointArray tau{};
  for (int k = 0; k < 2000; ++k) {
    for (std::size_t i = 0; i < tau.size(); ++i) tau[i] = 5.0 * (q0[i] - plant.state().q_rad[i]) - 3.0 * plant.state().qd_rad_s[i];
    plant.step(tau);
  }
}

TEST(PlantEngines, ParsePhysicsNamesTwoEnginesAndRefusesOthers) {
  Physics p = Physics::kOde;
  EXPECT_TRUE(parse_physics("mujoco", p));
  EXPECT_EQ(p, Physics::kMujoco);
  EXPECT_TRUE(parse_physics("ode", p));
  EXPECT_EQ(p, Physics::kOde);
  for (const char* bad : {"bullet", "", "ODE", "mujoco "}) EXPECT_FALSE(parse_physics(bad, p)) << bad;
  EXPECT_STREQ(physics_name(Physics::kMujoco), "mujoco");
  EXPECT_STREQ(physics_name(Physics::kOde), "ode");
}

TEST(PlantEngines, HoldTheSameRobotAndItStandsWhereTheOtherStands) {
  const JointArray q0 = standing_pose();
  Plant ode(with(Physics::kOde));
  Plant mujoco(with(Physics::kMujoco));
  const double r = robot::kTrunkOuterRadius_m;
  const double rho = robot::kAluminiumDensity_kg_m3;
  const double segments = robot::kCoxaLength_m + robot::kFemurLength_m + robot::kTibiaLength_m;
  const double mass = rho * (1.5 * std::sqrt(3.0) * r * r * robot::kTrunkHeight_m + 6.0 * robot::kPi * robot::kSegmentRadius_m *
                                                                                        robot::kSegmentRadius_m * segments);
  EXPECT_NEAR(mujoco.total_mass_kg(), mass, 1e-9 * mass);
  EXPECT_NEAR(ode.total_mass_kg(), mass, 1e-9 * mass);
  EXPECT_NEAR(mujoco.trunk_mass_kg(), ode.trunk_mass_kg(), 1e-9);
  EXPECT_TRUE(mujoco.trunk_inertia_kgm2().isApprox(ode.trunk_inertia_kgm2(), 1e-9));

  stand(ode, q0);
  stand(mujoco, q0);
  const PlantState& o = ode.state();
  const PlantState& m = mujoco.state();
  EXPECT_NEAR(m.position_m.z(), o.position_m.z(), 1.0e-3) << "the trunk's height after 2 s";
  EXPECT_LT(std::hypot(m.position_m.x(), m.position_m.y()), 0.5e-3) << "it stands: no drift";
  for (std::size_t i = 0; i < q0.size(); ++i) EXPECT_NEAR(m.q_rad[i], o.q_rad[i], 0.02) << "joint " << i;
  double feet_N = 0.0;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    EXPECT_TRUE(m.foot_contact[leg]) << "leg " << leg + 1;
    feet_N += m.foot_force_N[leg];
  }
  EXPECT_NEAR(feet_N, mass * robot::kEarthGravity_mps2, 0.02 * mass * robot::kEarthGravity_mps2) << "the feet carry the robot";
  EXPECT_NEAR(m.specific_force_mps2.z(), robot::kEarthGravity_mps2, 0.05) << "the accelerometer reads g at rest";
  EXPECT_FALSE(m.trunk_contact);
  EXPECT_FALSE(m.leg_contact);
  std::printf("[figure] standing 2 s: trunk z MuJoCo %.5f m, ODE %.5f m (%.2f mm apart); MuJoCo's drift %.2g m, feet %.2f N\n",
              m.position_m.z(), o.position_m.z(), 1e3 * std::abs(m.position_m.z() - o.position_m.z()),
              std::hypot(m.position_m.x(), m.position_m.y()), feet_N);
}

// MuJoCo's heightfield and tilted plane are the ground ODE samples: on each kind the robot
// settles at the same height and attitude in both (a heightfield laid out transposed or mirrored
// puts the feet on other bumps: centimetres).
TEST(PlantEngines, StandOnTheSameGround) {
  const JointArray q0 = standing_pose();
  for (const char* spec : {"rough:0.02", "rough:0.04", "mixed:0.04", "slope:10", "slope:-20"}) {
    PlantConfig c;
    ASSERT_EQ(parse_terrain(spec, c.terrain), "");
    c.terrain.seed = 7;
    Plant ode(with(Physics::kOde, c));
    Plant mujoco(with(Physics::kMujoco, c));
    stand(ode, q0);
    stand(mujoco, q0);
    const PlantState& o = ode.state();
    const PlantState& m = mujoco.state();
    EXPECT_NEAR(m.position_m.z(), o.position_m.z(), 1.0e-3) << spec;
    EXPECT_NEAR(m.rpy_rad.x(), o.rpy_rad.x(), 0.01) << spec << ": roll";
    EXPECT_NEAR(m.rpy_rad.y(), o.rpy_rad.y(), 0.01) << spec << ": pitch";
    std::printf("[figure] standing 2 s on %s: trunk z MuJoCo %.5f m, ODE %.5f m (%.2f mm apart); roll %.2f|%.2f deg, pitch %.2f|%.2f deg\n", spec,
                m.position_m.z(), o.position_m.z(), 1e3 * std::abs(m.position_m.z() - o.position_m.z()), m.rpy_rad.x() / robot::kDegToRad,
                o.rpy_rad.x() / robot::kDegToRad, m.rpy_rad.y() / robot::kDegToRad, o.rpy_rad.y() / robot::kDegToRad);
  }
}

// The gyro reads the trunk's rate in its own frame in both engines (MuJoCo's free joint keeps its
// angular velocity in the body frame, ODE's body in the world's): over a walk, the attitude's
// change from one step to the next is the reported rate times the step, within 1 % of its size.
TEST(PlantEngines, TheGyroIsTheAttitudesDerivativeInTheBodyFrame) {
  for (const Physics physics : {Physics::kOde, Physics::kMujoco}) {
    core::Controller<double> controller(core::ControllerConfig{}, core::Gait::kTripod);
    Plant plant(with(physics));
    plant.reset(standing_pose());
    core::JointSensors<double> sensors;
    const core::CpgInput<double> input{1.0, {4.712, 4.712, 4.712, 4.712, 4.712, 4.712}};
    double error_sq = 0.0, rate_sq = 0.0;
    for (int k = 0; k < 3000; ++k) {
      sensors.q_rad = plant.state().q_rad;
      sensors.qd_rad_s = plant.state().qd_rad_s;
      const Eigen::Quaterniond before = plant.state().attitude;
      plant.step(controller.tick(sensors, input).tau_Nm);
      if (k < 1000) continue;
      const Eigen::AngleAxisd turn(before.conjugate() * plant.state().attitude);  // in the body frame
      const Eigen::Vector3d measured = turn.angle() * turn.axis() / plant.config().step_s;
      error_sq += (measured - plant.state().angular_rate_rad_s).squaredNorm();
      rate_sq += measured.squaredNorm();
    }
    EXPECT_LT(std::sqrt(error_sq / rate_sq), 0.01) << physics_name(physics);
    std::printf("[figure] %s: gyro against the attitude's derivative, RMS %.2g of the rate's RMS %.3f rad/s\n", physics_name(physics),
                std::sqrt(error_sq / rate_sq), std::sqrt(rate_sq / 2000.0));
  }
}

TEST(PlantEngines, MujocoRefusesWhatOnlyOdeHas) {
  PlantConfig quick = with(Physics::kMujoco);
  quick.stepper = Stepper::kQuickStep;
  EXPECT_THROW(Plant{quick}, std::invalid_argument);
  PlantConfig cross = with(Physics::kMujoco);
  cross.foot = FootShape::kCross;
  EXPECT_THROW(Plant{cross}, std::invalid_argument);
}

}  // namespace
}  // namespace boogie::plant
