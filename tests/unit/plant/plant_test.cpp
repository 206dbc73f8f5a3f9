// The ODE plant: geometry, kinematics, standing, joint stops.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "boogie/common/kinematics.hpp"
#include "boogie/core/pd.hpp"
#include "boogie/plant/plant.hpp"

namespace boogie::plant {
namespace {

constexpr double kPi = robot::kPi;

/// A standing pose: hips 0, knees 10°, ankles −90°.
JointArray standing_pose() {
  JointArray q{};
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    q[leg * 3 + 0] = 0.0;
    q[leg * 3 + 1] = 10.0 * robot::kDegToRad;
    q[leg * 3 + 2] = -90.0 * robot::kDegToRad;
  }
  return q;
}

/// Thesis PD gains (table 5.2) holding a pose, as the firmware would.
JointArray hold(const PlantState& s, const JointArray& q_ref) {
  JointArray tau{};
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
    const auto g = core::kThesisPdGains[i % 3];
    bool fault = false;
    tau[i] = core::pd_torque_Nm(g.kp_Nm_per_rad, g.kd_Nms_per_rad, q_ref[i], s.q_rad[i], 0.0, s.qd_rad_s[i], &fault);
  }
  return tau;
}

TEST(Plant, MassAndInertiaMatchTheGeometry) {
  Plant plant(PlantConfig{});
  const double r = robot::kTrunkOuterRadius_m;
  const double h = robot::kTrunkHeight_m;
  const double trunk = 2700.0 * 1.5 * std::sqrt(3.0) * r * r * h;
  const double legs = 6.0 * 2700.0 * kPi * 0.01 * 0.01 * (0.03 + 0.12 + 0.09);
  EXPECT_NEAR(plant.trunk_mass_kg(), trunk, 1e-9);
  EXPECT_NEAR(plant.total_mass_kg(), trunk + legs, 1e-9);
  const Eigen::Matrix3d i = plant.trunk_inertia_kgm2();
  EXPECT_NEAR(i(2, 2), trunk * 5.0 / 12.0 * r * r, 1e-12);
  EXPECT_NEAR(i(0, 0), trunk * (5.0 / 24.0 * r * r + h * h / 12.0), 1e-12);
  EXPECT_NEAR(i(0, 1), 0.0, 1e-15);
  std::printf("[figure] mass: trunk %.4f kg, total %.4f kg\n", plant.trunk_mass_kg(), plant.total_mass_kg());
}

TEST(Plant, EncodersReadTheAnglesOfTheInitialPose) {
  Plant plant(PlantConfig{});
  JointArray q = standing_pose();
  q[0] = 0.3;    // leg 1 hip forward
  q[1] = 0.2;    // knee up
  q[2] = -1.8;
  q[15] = -0.4;  // leg 6 hip back
  plant.reset(q);
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) EXPECT_NEAR(plant.state().q_rad[i], q[i], 1e-9) << i;
}

TEST(Plant, HipPositiveMovesTheFootForwardOnBothSides) {
  for (std::size_t leg : {std::size_t{1}, std::size_t{4}}) {  // left middle, right middle
    const auto back = kinematics::leg_to_body(leg, kinematics::leg_points<double>(leg, -0.3, 0.0, -1.5).foot);
    const auto front = kinematics::leg_to_body(leg, kinematics::leg_points<double>(leg, 0.3, 0.0, -1.5).foot);
    EXPECT_GT(front.x, back.x + 0.05) << "leg " << leg + 1;
  }
}

TEST(Plant, InitialPoseTouchesTheGroundWithoutPenetration) {
  Plant plant(PlantConfig{});
  plant.reset(standing_pose());
  const auto pts = kinematics::leg_points<double>(0, 0.0, 10.0 * robot::kDegToRad, -kPi / 2);
  EXPECT_NEAR(plant.state().position_m.z(), -pts.foot.z + robot::kFootRadius_m, 1e-9);
  EXPECT_FALSE((plant.state().trunk_contact || plant.state().leg_contact));
  for (int n = 0; n < 20; ++n) plant.step(hold(plant.state(), standing_pose()));
  EXPECT_LT(plant.state().max_penetration_m, 1e-4);
  for (bool c : plant.state().foot_contact) EXPECT_TRUE(c);
}

class StandsStill : public ::testing::TestWithParam<double> {};

TEST_P(StandsStill, ForTenSecondsWithinAMillimetre) {
  PlantConfig config;
  config.gravity_mps2 = GetParam();
  Plant plant(config);
  const JointArray q = standing_pose();
  plant.reset(q);
  // Let it settle onto its feet: the thesis' PD (Kp 5, Kd 3) sags under the weight with a time
  // constant Kd/Kp = 0.6 s, so 3 s; then watch for 10 s.
  for (int n = 0; n < 3000; ++n) plant.step(hold(plant.state(), q));
  const Eigen::Vector3d start = plant.state().position_m;
  double penetration = 0.0;
  double drift = 0.0;
  Eigen::Vector3d drift_vec = Eigen::Vector3d::Zero();
  double range_excess = 0.0;
  double rms_qd = 0.0;
  for (int n = 0; n < 10000; ++n) {
    plant.step(hold(plant.state(), q));
    const PlantState& s = plant.state();
    penetration = std::max(penetration, s.max_penetration_m);
    if ((s.position_m - start).norm() > drift) {
      drift = (s.position_m - start).norm();
      drift_vec = s.position_m - start;
    }
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      const auto range = robot::joint_range(static_cast<robot::Joint>(i % 3));
      range_excess = std::max({range_excess, range.min_rad - s.q_rad[i], s.q_rad[i] - range.max_rad});
      rms_qd += s.qd_rad_s[i] * s.qd_rad_s[i];
    }
    ASSERT_FALSE((s.trunk_contact || s.leg_contact));
  }
  rms_qd = std::sqrt(rms_qd / (10000.0 * robot::kNumJoints));
  // Measured (docs/ARCHITECTURE.md, "Plant"): drift 0.13 / 0.04 / 0.02 mm under earth, mars and
  // moon gravity, penetration at most 4.6 µm, no joint past its range.
  EXPECT_LT(drift, 0.3e-3);
  EXPECT_LT(penetration, 10e-6);
  EXPECT_LE(range_excess, 0.0);
  std::printf("[figure] standing 10 s at g = %.3f: CG drift %.3g m (%.2g, %.2g, %.2g), penetration %.3g m, joint excess %.3g rad, "
              "CG height %.4f m, joint-rate RMS %.3g rad/s\n",
              GetParam(), drift, drift_vec.x(), drift_vec.y(), drift_vec.z(), penetration, range_excess, plant.state().position_m.z(), rms_qd);
}

INSTANTIATE_TEST_SUITE_P(Plant, StandsStill, ::testing::Values(robot::kEarthGravity_mps2, robot::kMarsGravity_mps2, robot::kMoonGravity_mps2));

TEST(Plant, TheServoRotorIsInertiaOfTheJointAlone) {
  // Floating in zero gravity, one knee driven at 1 N·m: with a rotor far heavier than the legs
  // (0.5 kg·m²) the knee accelerates at τ/J; the trunk, which the rotor's inertia must not load
  // about any other axis, barely turns.
  PlantConfig config;
  config.gravity_mps2 = 0.0;
  config.servo.reflected_inertia_kgm2 = 0.5;
  config.servo.viscous_friction_Nms_per_rad = 0.0;
  Plant plant(config);
  plant.reset(standing_pose());
  const std::size_t knee = robot::joint_index(0, robot::Joint::kKnee);
  JointArray tau{};
  tau[knee] = 1.0;
  const double q0 = plant.state().q_rad[knee];
  for (int n = 0; n < 100; ++n) plant.step(tau);  // 0.1 s
  const double expected = 0.5 * (1.0 / 0.5) * 0.1 * 0.1;  // ½·(τ/J)·t²
  EXPECT_NEAR(plant.state().q_rad[knee] - q0, expected, 0.05 * expected);
  EXPECT_LT(plant.state().angular_rate_rad_s.norm(), 0.01);
}

TEST(Plant, JointStopsHoldAgainstTenNewtonMetres) {
  // Every leg's joint j is driven at full torque from the standing pose into its stop, with
  // nothing else to hold it (zero gravity, the other joints unpowered): the slam must not tunnel
  // through (the rotor's momentum goes into the stop), and once it has settled the stop holds the
  // 10 N·m within its 2° transition.
  PlantConfig config;
  config.gravity_mps2 = 0.0;
  for (std::size_t j = 0; j < 3; ++j) {
    for (double sign : {-1.0, 1.0}) {
      Plant plant(config);
      plant.reset(standing_pose());
      JointArray tau{};
      for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) tau[leg * 3 + j] = sign * robot::kServoTorqueLimit_Nm;
      double worst_slam = 0.0;
      double worst_held = 0.0;
      const auto range = robot::joint_range(static_cast<robot::Joint>(j));
      for (int n = 0; n < 3000; ++n) {
        plant.step(tau);
        for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
          const double q = plant.state().q_rad[leg * 3 + j];
          ASSERT_TRUE(std::isfinite(q));
          const double excess = std::max(range.min_rad - q, q - range.max_rad);
          worst_slam = std::max(worst_slam, excess);
          if (n >= 1000) worst_held = std::max(worst_held, excess);
        }
      }
      // Measured: the slam overshoots 0.03-2.33 deg, and the settled stop holds 10 N m at 0.029 deg
      // (10 N m / 350 N m/deg, its stiffness).
      EXPECT_LT(worst_slam, 3.0 * robot::kDegToRad) << "joint " << j << " sign " << sign;
      EXPECT_LT(worst_held, 0.035 * robot::kDegToRad) << "joint " << j << " sign " << sign;
      std::printf("[figure] joint %zu driven at %+g N m into its stop: slam overshoot %.2f deg, held after 1 s at %.3f deg "
                  "past the stop\n",
                  j, sign * robot::kServoTorqueLimit_Nm, worst_slam / robot::kDegToRad, worst_held / robot::kDegToRad);
    }
  }
}

}  // namespace
}  // namespace boogie::plant

namespace boogie::plant {
namespace {

/// Stands 3 s on the given ground; returns the worst penetration after the first 0.5 s (the
/// settling onto the feet), whether anything but the feet touched, the tilt and the feet down.
struct StandResult {
  double penetration_m = 0.0;
  bool non_foot_contact = false;
  double tilt_rad = 0.0;
  int feet_down = 0;
};

StandResult stand(const PlantConfig& config) {
  Plant plant(config);
  const JointArray q = standing_pose();
  plant.reset(q);
  StandResult r;
  for (int n = 0; n < 3000; ++n) {
    plant.step(hold(plant.state(), q));
    if (n >= 500) r.penetration_m = std::max(r.penetration_m, plant.state().max_penetration_m);  // after touchdown
    r.non_foot_contact = r.non_foot_contact || (plant.state().trunk_contact || plant.state().leg_contact);
  }
  r.tilt_rad = std::max(std::abs(plant.state().rpy_rad.x()), std::abs(plant.state().rpy_rad.y()));
  for (bool c : plant.state().foot_contact) r.feet_down += c ? 1 : 0;
  return r;
}

TEST(Plant, StandsOnEveryTerrainWithOnlyItsFeet) {
  for (const char* spec : {"rough:0.02", "steps:0.02", "mixed:0.03"}) {
    PlantConfig config;
    ASSERT_EQ(parse_terrain(spec, config.terrain), "");
    config.terrain.seed = 3;
    const Plant probe(config);
    const Terrain terrain(config.terrain);
    // The plant's ground is the terrain's, and it is not flat where the robot stands or walks.
    double lo = 1.0;
    double hi = -1.0;
    for (double x = -0.5; x <= 0.5; x += 0.01) {
      EXPECT_DOUBLE_EQ(probe.ground_height_m(x, 0.1), terrain.height(x, 0.1));
      lo = std::min(lo, probe.ground_height_m(x, 0.1));
      hi = std::max(hi, probe.ground_height_m(x, 0.1));
    }
    EXPECT_GT(hi - lo, 0.01) << spec;
    const StandResult r = stand(config);
    EXPECT_FALSE(r.non_foot_contact) << spec;
    EXPECT_LT(r.penetration_m, 1e-3) << spec;
    EXPECT_GE(r.feet_down, 3) << spec;
    std::printf("[figure] standing on %s (seed 3): %d feet down, tilt %.2f deg, penetration %.3g m\n", spec, r.feet_down,
                r.tilt_rad / robot::kDegToRad, r.penetration_m);
  }
}

TEST(Plant, StandsOnAFiveDegreeSlope) {
  PlantConfig config;
  ASSERT_EQ(parse_terrain("slope:5", config.terrain), "");
  const StandResult r = stand(config);
  EXPECT_FALSE(r.non_foot_contact);
  EXPECT_LT(r.penetration_m, 1e-3);
  EXPECT_EQ(r.feet_down, 6);
  EXPECT_NEAR(r.tilt_rad, 5.0 * robot::kDegToRad, 2.0 * robot::kDegToRad);  // it lies on the slope
}

TEST(Plant, StandsOnCrossFeet) {
  PlantConfig config;
  config.foot = FootShape::kCross;
  const StandResult r = stand(config);
  EXPECT_FALSE(r.non_foot_contact);
  EXPECT_LT(r.penetration_m, 0.5e-3);
  EXPECT_EQ(r.feet_down, 6);
}

TEST(Plant, ParsesGravityOrRefuses) {
  double g = 0.0;
  EXPECT_TRUE(parse_gravity("mars", g));
  EXPECT_DOUBLE_EQ(g, robot::kMarsGravity_mps2);
  EXPECT_TRUE(parse_gravity("4.5", g));
  EXPECT_DOUBLE_EQ(g, 4.5);
  EXPECT_FALSE(parse_gravity("-1", g));
  EXPECT_FALSE(parse_gravity("jupiter", g));
}

}  // namespace
}  // namespace boogie::plant
