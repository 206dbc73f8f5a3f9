// Gait changes while walking: targets stay continuous (bounded change per tick) and the new
// pattern locks.
#include <cstdio>

#include <gtest/gtest.h>

#include "boogie/core/controller.hpp"
#include "cpg_harness.hpp"

namespace boogie::core {
namespace {

CpgInput<float> aligned_input(Gait gait) {
  CpgInput<float> in{};
  for (auto& t : in.theta_hk_rad) t = static_cast<float>(aligned_theta_hk_rad(gait_pattern(gait).duty_factor));
  return in;
}

TEST(GaitSwitch, TargetsStayWithinThePerTickLimitAndTheNewPatternLocksWithinSixSeconds) {
  const ControllerConfig config{};
  const double dt = 1.0 / config.rate_hz;
  // tripod -> ripple -> wave -> tripod -> wave -> ripple -> tripod: every change in both directions.
  const std::array<Gait, 7> sequence{Gait::kTripod, Gait::kRipple, Gait::kWave, Gait::kTripod,
                                     Gait::kWave, Gait::kRipple, Gait::kTripod};
  const double segment_s = 6.0 + 3.0 * 3.0;  // 6 s to lock, then three of the slowest (wave, 3 s) periods
  Controller<float> controller(config, sequence[0]);
  JointSensors<float> sensors{};
  double worst_step_rad = 0.0;
  double worst_lock_s = 0.0;
  for (std::size_t k = 1; k < sequence.size(); ++k) {
    const Gait gait = sequence[k];
    controller.set_gait(gait);
    const CpgInput<float> input = aligned_input(gait);
    test::CpgRecording rec;
    HopfState<float> last = controller.cpg().states()[0];
    const int steps = static_cast<int>(segment_s / dt);
    for (int n = 0; n < steps; ++n) {
      const auto before = controller.output().q_ref_rad;
      const auto& out = controller.tick(sensors, input);
      for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
        worst_step_rad = std::max(worst_step_rad, static_cast<double>(std::abs(out.q_ref_rad[i] - before[i])));
      }
      sensors.q_rad = out.q_ref_rad;  // perfect tracking: the PD plays no part here
      // The CPG steps every cpg_ticks_per_step ticks: record each of its states once.
      const HopfState<float> first = controller.cpg().states()[0];
      if (first.x != last.x || first.y != last.y) rec.add((n + 1) * dt, controller.cpg());
      last = first;
    }
    const auto lock = analysis::measure_lock(rec.hips(), test::wanted_offsets(gait), 6.0, 3.0);
    EXPECT_LT(lock.worst_error_deg, 3.0) << gait_name(sequence[k - 1]) << " -> " << gait_name(gait);
    ASSERT_GE(lock.locked_at_s, 0.0) << gait_name(sequence[k - 1]) << " -> " << gait_name(gait);
    EXPECT_LE(lock.locked_at_s, 6.0) << gait_name(sequence[k - 1]) << " -> " << gait_name(gait);
    worst_lock_s = std::max(worst_lock_s, lock.locked_at_s);
  }
  const double limit = config.max_target_rate_rad_s / config.rate_hz;
  // The slew limit clamps every step, so a bound at the limit could not fail: the targets glide
  // well inside it (measured 0.00995 rad a tick against 0.05), and the limit never binds.
  EXPECT_LT(worst_step_rad, 0.015);
  EXPECT_EQ(controller.counters().target_rate_limited, 0U);
  std::printf("[figure] gait switches (6 changes): largest target step %.5f rad/tick (limit %.5f), "
              "new pattern within 3 deg after at most %.2f s\n", worst_step_rad, limit, worst_lock_s);
}

TEST(GaitSwitch, TheTargetLimitNeverBindsInSteadyWalking) {
  for (Gait gait : kAllGaits) {
    Controller<float> controller(ControllerConfig{}, gait);
    JointSensors<float> sensors{};
    const CpgInput<float> input = aligned_input(gait);
    for (int n = 0; n < 10000; ++n) controller.tick(sensors, input);
    EXPECT_EQ(controller.counters().target_rate_limited, 0U) << gait_name(gait);
  }
}

}  // namespace
}  // namespace boogie::core
