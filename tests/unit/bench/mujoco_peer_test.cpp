// The physics peer of the benchmarks (tests/bench/mujoco_model.hpp) is the ODE plant's robot: the
// same mass, and standing under the same PD from the same pose it settles where the plant does.
#include <cmath>

#include <gtest/gtest.h>

#include "boogie/common/robot.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/plant/plant.hpp"
#include "mujoco_model.hpp"

namespace boogie::bench {
namespace {

TEST(MujocoPeer, IsThePlantsRobotAndStandsWhereThePlantStands) {
  const plant::PlantConfig config;
  const core::Controller<double> controller(core::ControllerConfig{}, core::Gait::kTripod);
  std::array<double, 18> q0{};
  for (std::size_t i = 0; i < q0.size(); ++i) q0[i] = controller.output().q_ref_rad[i];
  plant::Plant ode(config);
  ode.reset(q0);
  MujocoRobot mujoco(config, q0, ode.state().position_m.z());

  const double r = robot::kTrunkOuterRadius_m;
  const double rho = robot::kAluminiumDensity_kg_m3;
  const double segments = robot::kCoxaLength_m + robot::kFemurLength_m + robot::kTibiaLength_m;
  const double mass = rho * (1.5 * std::sqrt(3.0) * r * r * robot::kTrunkHeight_m + 6.0 * robot::kPi * robot::kSegmentRadius_m *
                                                                                        robot::kSegmentRadius_m * segments);
  EXPECT_NEAR(mujoco.total_mass_kg(), mass, 1e-9 * mass);

  std::array<double, 18> tau{};
  for (int k = 0; k < 2000; ++k) {  // 2 s under the benchmark's PD
    for (std::size_t i = 0; i < tau.size(); ++i) tau[i] = 5.0 * (q0[i] - ode.state().q_rad[i]) - 3.0 * ode.state().qd_rad_s[i];
    ode.step(tau);
    for (std::size_t i = 0; i < tau.size(); ++i) tau[i] = 5.0 * (q0[i] - mujoco.q_rad(i)) - 3.0 * mujoco.qd_rad_s(i);
    mujoco.step(tau);
  }
  const std::array<double, 3> p = mujoco.trunk_position_m();
  // Measured: MuJoCo's trunk stands 0.7 mm lower (its soft contacts let the feet sink a little
  // more than ODE's) and drifts 0.11 mm; the bounds leave 0.3 mm and 0.4 mm.
  EXPECT_NEAR(p[2], ode.state().position_m.z(), 1.0e-3) << "the trunk's height after 2 s";
  EXPECT_LT(std::hypot(p[0], p[1]), 0.5e-3) << "it stands: no drift";
  for (std::size_t i = 0; i < tau.size(); ++i) EXPECT_NEAR(mujoco.q_rad(i), ode.state().q_rad[i], 0.02) << "joint " << i;
  std::printf("[figure] MuJoCo peer after 2 s standing: trunk z %.5f m (ODE %.5f m: %.2f mm apart), drift %.2g m\n", p[2],
              ode.state().position_m.z(), 1e3 * std::abs(p[2] - ode.state().position_m.z()), std::hypot(p[0], p[1]));
}

}  // namespace
}  // namespace boogie::bench
