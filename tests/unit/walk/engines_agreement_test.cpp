// The two physics engines walk the same robot alike (issue 23's agreement): the firmware through
// the wire, its bare CPG, on flat ground, in ODE and in MuJoCo. The figures go to
// docs/ARCHITECTURE.md, "Two physics engines".
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "boogie/walk/walk.hpp"

namespace boogie::walk {
namespace {

WalkSummary walk_in(plant::Physics physics, core::Gait gait) {
  WalkSpec spec;
  spec.gait = gait;
  spec.plant.physics = physics;
  return run_walk(spec).summary;
}

struct GaitCase {
  core::Gait gait;
  const char* name;
  /// How far MuJoCo's forward velocity may be from ODE's, a fraction of it: the 10 % for
  /// the tripod; the ripple and the wave push their sliding feet at the 10 N·m limit, and MuJoCo's
  /// convex friction lets them walk 17-18 % faster (measured; docs/ARCHITECTURE.md, "Two physics
  /// engines"): their bound holds that difference, not a better one.
  double velocity_tolerance;
};

class EnginesAgree : public ::testing::TestWithParam<GaitCase> {};

// Forward velocity within the case's tolerance of ODE's and every leg's duty factor within 10 %
// (the bounds), the tripod's touchdowns once a cycle in both, no fall; the trunk's
// height, the drift, the largest torque and the cost of transport are printed beside ODE's.
TEST_P(EnginesAgree, TheBareCpgWalksAtTheSameSpeedAndDutyFactors) {
  const WalkSummary ode = walk_in(plant::Physics::kOde, GetParam().gait);
  const WalkSummary mj = walk_in(plant::Physics::kMujoco, GetParam().gait);
  ASSERT_FALSE(ode.fell) << ode.done_reason.value_or("");
  ASSERT_FALSE(mj.fell) << mj.done_reason.value_or("");
  EXPECT_NEAR(mj.mean_forward_velocity_mps, ode.mean_forward_velocity_mps, GetParam().velocity_tolerance * ode.mean_forward_velocity_mps);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    EXPECT_NEAR(mj.duty_factor[leg], ode.duty_factor[leg], 0.1 * ode.duty_factor[leg]) << "leg " << leg + 1;
    if (GetParam().gait == core::Gait::kTripod) {
      EXPECT_GE(mj.touchdowns_per_cycle[leg], 0.9) << "leg " << leg + 1;
      EXPECT_LE(mj.touchdowns_per_cycle[leg], 1.1) << "leg " << leg + 1;
    }
  }
  std::printf("[figure] %s, ODE | MuJoCo: %.4f | %.4f m/s; duty", GetParam().name, ode.mean_forward_velocity_mps, mj.mean_forward_velocity_mps);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) std::printf(" %.2f|%.2f", ode.duty_factor[leg], mj.duty_factor[leg]);
  std::printf("; touchdowns/cycle");
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) std::printf(" %.2f|%.2f", ode.touchdowns_per_cycle[leg], mj.touchdowns_per_cycle[leg]);
  std::printf("; fewest feet down %d|%d; CG %.4f-%.4f | %.4f-%.4f m; drift %+.3f|%+.3f m; heading %+.1f|%+.1f deg; max torque %.2f|%.2f N m; "
              "CoT %.3f|%.3f\n",
              ode.stance_legs_min, mj.stance_legs_min, ode.cg_height_min_m, ode.cg_height_max_m, mj.cg_height_min_m, mj.cg_height_max_m,
              ode.lateral_drift_m, mj.lateral_drift_m, ode.heading_change_rad / robot::kDegToRad, mj.heading_change_rad / robot::kDegToRad,
              ode.max_abs_torque_Nm, mj.max_abs_torque_Nm, ode.cost_of_transport.value_or(0.0), mj.cost_of_transport.value_or(0.0));
}

INSTANTIATE_TEST_SUITE_P(Gaits, EnginesAgree,
                         ::testing::Values(GaitCase{core::Gait::kTripod, "tripod", 0.10}, GaitCase{core::Gait::kRipple, "ripple", 0.25},
                                           GaitCase{core::Gait::kWave, "wave", 0.25}),
                         [](const ::testing::TestParamInfo<GaitCase>& p) { return std::string(p.param.name); });

// The thesis' validation gait (5.3, open loop): its CG path in both engines, sampled each second,
// within 10 % of ODE's distance of each other, and its height band within 2 mm.
TEST(EnginesAgreeOn, TheValidationGaitsCgPath) {
  WalkSpec spec;
  spec.controller = ControllerKind::kValidation;
  spec.plant.physics = plant::Physics::kOde;
  const WalkResult ode = run_walk(spec);
  spec.plant.physics = plant::Physics::kMujoco;
  const WalkResult mj = run_walk(spec);
  ASSERT_FALSE(ode.summary.fell);
  ASSERT_FALSE(mj.summary.fell);
  ASSERT_EQ(ode.trace.size(), mj.trace.size());
  const double bound = 0.1 * ode.summary.distance_m;
  double worst = 0.0;
  std::printf("[figure] validation gait's CG, t: ODE (x, y) | MuJoCo (x, y) [m]:");
  const std::size_t every = ode.trace.size() / 10;
  for (std::size_t k = every; k < ode.trace.size(); k += every) {
    const auto& a = ode.trace[k].position_m;
    const auto& b = mj.trace[k].position_m;
    worst = std::max(worst, std::hypot(a[0] - b[0], a[1] - b[1]));
    std::printf(" %.0f s: (%.3f, %+.3f) | (%.3f, %+.3f);", ode.trace[k].t_s, a[0], a[1], b[0], b[1]);
  }
  std::printf(" farthest apart %.3f m; CG height %.4f-%.4f | %.4f-%.4f m\n", worst, ode.summary.cg_height_min_m, ode.summary.cg_height_max_m,
              mj.summary.cg_height_min_m, mj.summary.cg_height_max_m);
  EXPECT_LT(worst, bound);
  EXPECT_NEAR(mj.summary.cg_height_min_m, ode.summary.cg_height_min_m, 0.002);
  EXPECT_NEAR(mj.summary.cg_height_max_m, ode.summary.cg_height_max_m, 0.002);
}

}  // namespace
}  // namespace boogie::walk
