// Walking in simulation: the core drives the plant lock-stepped.
#include <cmath>
#include <cstdio>
#include <cstring>

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include "boogie/bus/timing.hpp"
#include "boogie/common/can/frame.hpp"
#include "boogie/common/can/quantize.hpp"
#include "boogie/core/firmware_node.hpp"
#include "boogie/fw/policy_blob.hpp"
#include "boogie/nodes/plant_nodes.hpp"
#include "boogie/walk/walk.hpp"
#include "torque_limit.hpp"

namespace boogie::walk {
namespace {

struct GaitGravity {
  core::Gait gait;
  double gravity_mps2;
  const char* name;
  double measured_velocity_mps;  ///< docs/ARCHITECTURE.md, "Walking" (these walks are deterministic)
};

class CpgWalks : public ::testing::TestWithParam<GaitGravity> {};

// Without a policy, μ = 1 and the aligned θ_h^k, the default controller scaled to the gravity (as
// `boogie walk` runs it): no isdone criterion and forward progress in 10 s, duty factors measured
// from the foot contacts within 0.1 of β, and the tripod always on at least three feet.
TEST_P(CpgWalks, ForwardForTenSecondsWithoutFalling) {
  WalkSpec spec;
  spec.gait = GetParam().gait;
  spec.plant.gravity_mps2 = GetParam().gravity_mps2;
  spec.control = core::for_gravity(spec.control, spec.plant.gravity_mps2);
  const WalkResult r = run_walk(spec);
  const WalkSummary& s = r.summary;
  EXPECT_FALSE(s.fell) << s.done_reason.value_or("");
  EXPECT_FALSE(s.done_reason.has_value()) << *s.done_reason;
  EXPECT_NEAR(s.sim_time_s, 10.0, 1e-9);
  // Within 5 % of the documented speed; lateral drift at most 2.6 cm, duty factors at most 0.03
  // from β (measured, every case).
  EXPECT_NEAR(s.mean_forward_velocity_mps, GetParam().measured_velocity_mps, 0.05 * GetParam().measured_velocity_mps);
  EXPECT_LT(std::abs(s.lateral_drift_m), 0.035);
  test::expect_torque_within_limit(s, GetParam().name);
  const double beta = core::gait_pattern(spec.gait).duty_factor;
  double worst_duty = 0.0;
  for (double d : s.duty_factor) worst_duty = std::max(worst_duty, std::abs(d - beta));
  EXPECT_LT(worst_duty, 0.04);
  if (spec.gait == core::Gait::kTripod) {
    EXPECT_GE(s.stance_legs_min, 3);  // statically stable at every tick
  }
  // Touchdowns per CPG cycle, bounded on both sides. The tripod steps once a cycle with every
  // foot. In the ripple and the wave a front foot that has just landed lifts again for 36-50 ms
  // when a rear leg of the other side lifts (measured; docs/ARCHITECTURE.md, "Walking"): a
  // second touchdown in some cycles, never a skipped step, never more than two.
  const bool tripod = spec.gait == core::Gait::kTripod;
  std::string steps;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    EXPECT_GE(s.touchdowns_per_cycle[leg], 0.9) << "leg " << leg + 1;
    EXPECT_LE(s.touchdowns_per_cycle[leg], tripod ? 1.1 : 2.0) << "leg " << leg + 1;
    char b[48];
    std::snprintf(b, sizeof b, " %.2f (%d)", s.touchdowns_per_cycle[leg], s.contact_chatter[leg]);
    steps += b;
  }
  std::printf("[figure] %s %s: forward %.3f m/s (%.2f m in 10 s), lateral %+.3f m, heading %+.1f deg, "
              "CG %.4f..%.4f m, duty factors off beta by up to %.2f, fewest feet down %d, touchdowns per cycle (chatter) legs 1-6%s, "
              "stopped: %s\n",
              std::string(core::gait_name(spec.gait)).c_str(), GetParam().name, s.mean_forward_velocity_mps, s.distance_m,
              s.lateral_drift_m, s.heading_change_rad * 180.0 / robot::kPi, s.cg_height_min_m, s.cg_height_max_m,
              worst_duty, s.stance_legs_min, steps.c_str(), s.done_reason.value_or("no").c_str());
}

INSTANTIATE_TEST_SUITE_P(
    Walk, CpgWalks,
    ::testing::Values(GaitGravity{core::Gait::kTripod, robot::kEarthGravity_mps2, "earth", 0.212},
                      GaitGravity{core::Gait::kRipple, robot::kEarthGravity_mps2, "earth", 0.062},
                      GaitGravity{core::Gait::kWave, robot::kEarthGravity_mps2, "earth", 0.040},
                      GaitGravity{core::Gait::kTripod, robot::kMarsGravity_mps2, "mars", 0.130},
                      GaitGravity{core::Gait::kRipple, robot::kMarsGravity_mps2, "mars", 0.038},
                      GaitGravity{core::Gait::kWave, robot::kMarsGravity_mps2, "mars", 0.025},
                      GaitGravity{core::Gait::kTripod, robot::kMoonGravity_mps2, "moon", 0.085},
                      GaitGravity{core::Gait::kRipple, robot::kMoonGravity_mps2, "moon", 0.025},
                      GaitGravity{core::Gait::kWave, robot::kMoonGravity_mps2, "moon", 0.016}),
    [](const ::testing::TestParamInfo<GaitGravity>& p) {
      return std::string(core::gait_name(p.param.gait)) + "_" + p.param.name;
    });

TEST(Walk, ValidationGaitMovesForwardAlongX) {
  WalkSpec spec;
  spec.controller = ControllerKind::kValidation;
  const WalkResult r = run_walk(spec);
  const WalkSummary& s = r.summary;
  EXPECT_FALSE(s.fell);
  // Measured: 1.722 m in 10 s, heading +5.3°, lateral +0.194 m (11 % of the distance). The scripted gait is open
  // loop and yaws; until the plant's friction pyramid turned with the trunk (docs/ARCHITECTURE.md, "Plant"), the
  // pyramid fixed on the world's axes held it near heading 0 (then: +0.019 m, 1.1 %).
  EXPECT_NEAR(s.mean_forward_velocity_mps, 0.171, 0.01);
  EXPECT_LT(std::abs(s.heading_change_rad), 0.15);
  EXPECT_LT(std::abs(s.lateral_drift_m), 0.15 * s.distance_m);
  // After the first second the CG stays within ±5 mm of where it started (thesis fig. 5.9).
  const double h0 = r.trace.front().position_m[2];
  EXPECT_LT(std::abs(s.cg_height_min_m - h0), 0.005);
  EXPECT_LT(std::abs(s.cg_height_max_m - h0), 0.005);
  std::printf("[figure] validation gait (thesis 5.3): %.3f m in 10 s along x (lateral %+.3f m); CG height after 1 s "
              "%.4f..%.4f m against %.4f m at the start\n",
              s.distance_m, s.lateral_drift_m, s.cg_height_min_m, s.cg_height_max_m, h0);
}

// Standstill: μ = 0 lets the CPG decay to its centre; the thesis PD (Kp 5, Kd 3 on the hip) must
// hold the robot without oscillating. Bound: 0.01 rad/s RMS, the rate of a ±0.1° wobble at 2 Hz,
// far below the 0.5 rad/s a joint moves at in walking.
TEST(Walk, ServoLoopWithTheThesisGainsDoesNotOscillateAtStandstill) {
  WalkSpec spec;
  spec.control.pd = core::kThesisPdGains;
  spec.mu = 0.0;
  spec.settle_s = 3.0;
  spec.duration_s = 8.0;
  const WalkResult r = run_walk(spec);
  EXPECT_FALSE(r.summary.fell);
  EXPECT_LT(r.summary.joint_rate_rms_rad_s, 0.01);
  std::printf("[figure] standstill with the thesis PD gains: joint-rate RMS %.2g rad/s over 5 s (bound 0.01)\n",
              r.summary.joint_rate_rms_rad_s);
}

/// Two walks' joint angles and targets, tick by tick, to the last digit.
void expect_same_trace(const WalkResult& a, const WalkResult& b) {
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    ASSERT_EQ(a.trace[i].q_rad, b.trace[i].q_rad) << "tick " << i;
    ASSERT_EQ(a.trace[i].q_ref_rad, b.trace[i].q_ref_rad) << "tick " << i;
  }
}

TEST(Walk, TheSameSpecGivesTheSameTraceBitForBit) {
  WalkSpec spec;
  spec.duration_s = 2.0;
  spec.gait = core::Gait::kRipple;
  const WalkResult a = run_walk(spec);
  const WalkResult b = run_walk(spec);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t k = 0; k < a.trace.size(); ++k) {
    ASSERT_EQ(std::memcmp(&a.trace[k].q_rad, &b.trace[k].q_rad, sizeof a.trace[k].q_rad), 0) << k;
    ASSERT_EQ(std::memcmp(&a.trace[k].position_m, &b.trace[k].position_m, sizeof a.trace[k].position_m), 0) << k;
  }
}

TEST(Walk, DoneCriteriaFireOnAFall) {
  plant::PlantState s;
  s.position_m = {0.0, 0.0, 0.01};
  EXPECT_EQ(check_done(DoneCriteria{}, s, 0.0).value_or(""), "cg_below_min");
  s.position_m = {0.0, 0.0, 0.08};
  s.rpy_rad = {1.0, 0.0, 0.0};
  EXPECT_EQ(check_done(DoneCriteria{}, s, 0.0).value_or(""), "roll");
  s.rpy_rad = {0.0, 0.0, 0.0};
  s.leg_contact = true;
  EXPECT_EQ(check_done(DoneCriteria{}, s, 0.0).value_or(""), "leg_contact");
  DoneCriteria stumbles;
  stumbles.leg_contact = false;
  EXPECT_FALSE(check_done(stumbles, s, 0.0).has_value());
  s.trunk_contact = true;
  EXPECT_EQ(check_done(stumbles, s, 0.0).value_or(""), "trunk_contact");
  s.trunk_contact = s.leg_contact = false;
  EXPECT_FALSE(check_done(DoneCriteria{}, s, 0.0).has_value());
}

}  // namespace
}  // namespace boogie::walk

namespace boogie::walk {
namespace {

// The controller sees the world through realistic sensor noise and 12-bit encoders.
TEST(Walk, TripodWalksThroughRealisticSensorNoise) {
  WalkSpec spec;
  spec.sensors = plant::SensorConfig::realistic(7);
  const WalkResult r = run_walk(spec);
  EXPECT_FALSE(r.summary.fell);
  // Measured 0.212 m/s, as without noise, and +0.4 deg of heading.
  EXPECT_GT(r.summary.mean_forward_velocity_mps, 0.9 * 0.212);
  EXPECT_LT(std::abs(r.summary.heading_change_rad), 2.0 * robot::kDegToRad);
  std::printf("[figure] tripod with realistic sensor noise: %.3f m/s, heading %+.1f deg\n", r.summary.mean_forward_velocity_mps,
              r.summary.heading_change_rad / robot::kDegToRad);
}

TEST(Walk, TripodWalksOnRoughGroundOverStepsAndUpASlope) {
  // The bare tripod (no policy, no host): the feet lift 2.9 cm, up to 5 cm once a touchdown came
  // early (the raised lift). On rough ground of 1 cm every walk runs its 10 s and no leg touches
  // the ground. Over 2 cm blocks the shins catch the edges (0.24-1.0 s of the 10 s, measured), a
  // stumble and not a fall on a heightfield (DoneCriteria::leg_contact); it yaws, but walks on.
  struct Ground {
    const char* spec;
    std::uint64_t seeds;
    double min_vx_mps;
  };
  for (const Ground& g : {Ground{"rough:0.01", 12, 0.18}, Ground{"steps:0.02", 4, 0.15}}) {
    for (std::uint64_t seed = 1; seed <= g.seeds; ++seed) {
      WalkSpec spec;
      ASSERT_EQ(plant::parse_terrain(g.spec, spec.plant.terrain), "");
      spec.plant.terrain.seed = seed;
      const WalkResult r = run_walk(spec);
      // Measured: rough 0.206-0.218 m/s (0.212 on flat ground); steps 0.180-0.197 m/s (0.083-0.164
      // before the raised lift).
      EXPECT_FALSE(r.summary.fell) << g.spec << " seed " << seed << ": " << r.summary.done_reason.value_or("");
      EXPECT_DOUBLE_EQ(r.summary.sim_time_s, spec.duration_s) << g.spec << " seed " << seed;
      EXPECT_GT(r.summary.mean_forward_velocity_mps, g.min_vx_mps) << g.spec << " seed " << seed;
      std::printf("[figure] tripod on %s, seed %llu: %.3f m/s forward for %.2f s, heading %+.1f deg, legs on the ground %.3f s\n", g.spec,
                  static_cast<unsigned long long>(seed), r.summary.mean_forward_velocity_mps, r.summary.sim_time_s,
                  r.summary.heading_change_rad / robot::kDegToRad, r.summary.leg_contact_s);
    }
  }
  WalkSpec slope;
  ASSERT_EQ(plant::parse_terrain("slope:5", slope.plant.terrain), "");
  const WalkResult r = run_walk(slope);
  EXPECT_FALSE(r.summary.done_reason.has_value()) << r.summary.done_reason.value_or("");
  EXPECT_GT(r.summary.mean_forward_velocity_mps, 0.9 * 0.182);  // measured 0.182 m/s
  std::printf("[figure] tripod up a 5 deg slope: %.3f m/s forward, heading %+.1f deg\n", r.summary.mean_forward_velocity_mps,
              r.summary.heading_change_rad / robot::kDegToRad);
}

TEST(Walk, TheLevelingBendsTheRearKneesDownhill) {
  // Down a 15° slope the trunk pitches nose down: the reflex bends the rear knees (their hips
  // are the high ones) until the integrated pitch bends them by its 12° limit, the middle legs'
  // by half as much, the front legs' not at all. Measured on the plant, in stance after 2 s: the
  // rear knees 12.7° above the front ones with the reflex, 0.9° without.
  const auto knee_gap = [](bool reflex) {
    WalkSpec spec;
    spec.duration_s = 4.0;
    EXPECT_EQ(plant::parse_terrain("slope:-15", spec.plant.terrain), "");
    if (!reflex) spec.control.reflex = core::ControllerConfig::thesis().reflex;
    const WalkResult r = run_walk(spec);
    EXPECT_FALSE(r.summary.fell) << r.summary.done_reason.value_or("");
    double rear = 0.0;
    double front = 0.0;
    int n_rear = 0;
    int n_front = 0;
    for (const WalkSample& s : r.trace) {
      if (s.t_s < 2.0) continue;
      for (std::size_t leg : {std::size_t{0}, std::size_t{2}, std::size_t{3}, std::size_t{5}}) {
        if (!s.contact[leg]) continue;
        const double q = s.q_rad[robot::joint_index(leg, robot::Joint::kKnee)];
        const bool is_rear = leg == 2 || leg == 3;
        (is_rear ? rear : front) += q;
        ++(is_rear ? n_rear : n_front);
      }
    }
    EXPECT_GT(n_rear, 500);
    EXPECT_GT(n_front, 500);
    return (rear / std::max(n_rear, 1) - front / std::max(n_front, 1)) / robot::kDegToRad;
  };
  const double with_reflex = knee_gap(true);
  const double without = knee_gap(false);
  std::printf("[figure] down a 15 deg slope, stance knees rear minus front: %.1f deg with the leveling, %.1f deg without\n", with_reflex,
              without);
  EXPECT_GT(with_reflex - without, 6.0);
  EXPECT_LT(with_reflex - without, 12.5);  // never past the reflex's limit
  EXPECT_LT(std::abs(without), 2.0);
}

TEST(Walk, AnEarlyTouchdownRaisesTheLiftOverBlocksAndNeverOnFlatGround) {
  // The bare tripod commanded 0.3 m/s for 6 s. Over 2 cm blocks a foot that lands on a block's
  // top raises every knee's lift by up to 10°: the firmware's knee targets peak near 24°, and the
  // robot gets further than with the raise off. On flat ground no touchdown is early: the targets
  // peak at the map's 14°.
  const auto walk = [](const char* ground, bool raise) {
    WalkSpec spec;
    spec.duration_s = 6.0;
    auto plan = std::make_shared<host::HostPlan>();
    plan->script = {{0.0, {host::Action::kWalk, core::Gait::kTripod, 0.3, 0.0}}};
    spec.host = plan;
    EXPECT_EQ(plant::parse_terrain(ground, spec.plant.terrain), "");
    spec.control.reflex.level_gain_per_s = 0.0;  // the leveling's shift would ride on the lift
    if (!raise) spec.control.reflex.raise_lift_rad = 0.0;
    const WalkResult r = run_walk(spec);
    EXPECT_FALSE(r.summary.fell) << ground << ": " << r.summary.done_reason.value_or("");
    double peak = 0.0;
    for (const WalkSample& s : r.trace) {
      for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) peak = std::max(peak, s.q_ref_rad[robot::joint_index(leg, robot::Joint::kKnee)]);
    }
    return std::pair{peak / robot::kDegToRad, command_progress(r.summary).value_or(0.0)};
  };
  const auto [blocks_peak, blocks_way] = walk("steps:0.02", true);
  const auto [plain_peak, plain_way] = walk("steps:0.02", false);
  const auto [flat_peak, flat_way] = walk("flat", true);
  std::printf("[figure] over 2 cm blocks: knee targets peak %.1f deg, %.2f of the way with the raise; %.1f deg, %.2f without; flat %.1f deg, %.2f\n",
              blocks_peak, blocks_way, plain_peak, plain_way, flat_peak, flat_way);
  EXPECT_GT(blocks_peak, 22.0);
  EXPECT_LE(blocks_peak, 24.0 + 1e-6);  // 14° + 10°
  EXPECT_LT(plain_peak, 14.5);
  EXPECT_LT(flat_peak, 14.5);
  EXPECT_GT(flat_peak, 13.5);
  EXPECT_GT(blocks_way, 1.2 * plain_way);
}

}  // namespace
}  // namespace boogie::walk

namespace boogie::walk {
namespace {

// dWorldStep is the reference. A faster stepper would have to match its walking metrics within
// 5%; this measures how far dWorldQuickStep (50 iterations) is, so the docs can say why it is
// not the default: it does not walk (measured −0.033 m/s against 0.212, the CG 30 % low).
TEST(Walk, QuickStepAgainstTheWorldStepReference) {
  WalkSpec reference;
  WalkSpec quick;
  quick.plant.stepper = plant::Stepper::kQuickStep;
  const WalkSummary a = run_walk(reference).summary;
  const WalkSummary b = run_walk(quick).summary;
  ASSERT_GT(a.mean_forward_velocity_mps, 0.0);
  EXPECT_LT(std::abs(b.mean_forward_velocity_mps), 0.25 * a.mean_forward_velocity_mps) << "QuickStep walks: the docs are out of date";
  EXPECT_LT(b.cg_height_min_m, 0.9 * a.cg_height_min_m);
  const auto rel = [](double x, double ref) { return 100.0 * std::abs(x - ref) / std::max(std::abs(ref), 1e-9); };
  std::printf("[figure] tripod, dWorldQuickStep(50) vs dWorldStep: velocity %.3f vs %.3f m/s (%.0f%%), CG min %.4f vs %.4f m "
              "(%.1f%%), duty leg 1 %.2f vs %.2f (%.0f%%), fell %d\n",
              b.mean_forward_velocity_mps, a.mean_forward_velocity_mps, rel(b.mean_forward_velocity_mps, a.mean_forward_velocity_mps),
              b.cg_height_min_m, a.cg_height_min_m, rel(b.cg_height_min_m, a.cg_height_min_m), b.duty_factor[0], a.duty_factor[0],
              rel(b.duty_factor[0], a.duty_factor[0]), b.fell);
}

}  // namespace
}  // namespace boogie::walk

namespace boogie::walk {
namespace {

TEST(Walk, LongRunsKeepABoundedTrace) {
  WalkSpec spec;
  spec.duration_s = 3.0;
  spec.max_trace_samples = 1000;
  const WalkResult r = run_walk(spec);
  EXPECT_EQ(r.trace.size(), 1000U);  // every 3rd of 3,000 ticks
  EXPECT_NEAR(r.trace.back().t_s, 3.0, 1e-9);
  EXPECT_NEAR(r.summary.sim_time_s, 3.0, 1e-9);
}

}  // namespace
}  // namespace boogie::walk

namespace boogie::walk {
namespace {

// Lock-stepped, the firmware in its own thread on the virtual bus gives the very numbers of the
// default, the local bus (its node run by the walk's thread): every frame is encoded, protected
// and decoded alike, and the tick's inputs are the same.
TEST(Walk, TheVirtualBusGivesTheLocalBussNumbers) {
  WalkSpec local;
  local.duration_s = 3.0;
  WalkSpec over_bus = local;
  over_bus.bus.can_url.clear();  // a virtual bus served here
  const WalkResult a = run_walk(local);
  const WalkResult b = run_walk(over_bus);
  EXPECT_EQ(a.summary.distance_m, b.summary.distance_m);
  EXPECT_EQ(a.summary.mean_forward_velocity_mps, b.summary.mean_forward_velocity_mps);
  EXPECT_EQ(a.summary.heading_change_rad, b.summary.heading_change_rad);
  EXPECT_EQ(a.summary.duty_factor, b.summary.duty_factor);
  EXPECT_EQ(a.summary.max_abs_torque_Nm, b.summary.max_abs_torque_Nm);
  EXPECT_EQ(a.summary.max_abs_controller_torque_Nm, b.summary.max_abs_controller_torque_Nm);
  EXPECT_EQ(a.summary.max_abs_command_torque_Nm, b.summary.max_abs_command_torque_Nm);
  expect_same_trace(a, b);
  ASSERT_TRUE(b.summary.bus.has_value());
  const BusReport& r = *b.summary.bus;
  EXPECT_EQ(r.path, "virtual");
  ASSERT_TRUE(r.firmware.has_value());  // the firmware ran here, as a thread
  const BusReport& l = *a.summary.bus;
  EXPECT_EQ(l.path, "local");
  ASSERT_TRUE(l.firmware.has_value());
  // The same frames, but for the firmware's announcements before the first SYNC (one on the
  // local bus; every 100 ms of the wall clock from the firmware's thread).
  EXPECT_EQ(l.frames_sent_by_plant, r.frames_sent_by_plant);
  EXPECT_EQ(l.frames_received_by_plant, r.frames_received_by_plant - (r.firmware->heartbeats_sent - l.firmware->heartbeats_sent));
  EXPECT_EQ(l.firmware->node.frames, r.firmware->node.frames);
  EXPECT_EQ(l.firmware->node.rejected + l.plant_rejected, 0U);
  ASSERT_EQ(l.buses.size(), r.buses.size());
  for (std::size_t i = 0; i < l.buses.size(); ++i) {
    EXPECT_DOUBLE_EQ(l.buses[i].load, r.buses[i].load) << "bus " << i;  // the same frames' worst-case times
  }
  const fw::FirmwareReport& f = *r.firmware;
  // Six leg commands a tick, and the heartbeats: at least one announcement before the first
  // SYNC and one every 100 ticks, on each of the three buses.
  EXPECT_EQ(f.frames_sent, 3000U * 6U + f.heartbeats_sent);
  EXPECT_GE(f.heartbeats_sent, 3U * (1U + 30U));
  EXPECT_EQ(f.heartbeats_sent % 3U, 0U);
  EXPECT_EQ(f.node.safe_entries, 0U);
  EXPECT_EQ(f.node.feedback_e2e.crc_errors + f.node.feedback_e2e.lost + f.node.feedback_e2e.wrong_sequence, 0U);
  EXPECT_EQ(r.frames_received_by_plant, f.frames_sent);  // the plant hears all the firmware sent
  EXPECT_EQ(r.servo_timeout_leg_ticks, 0U);
  ASSERT_EQ(r.buses.size(), 3U);
  // Measured 59.6 / 63.8 / 59.6 %, under the worst-case 61.2 / 64.3 / 60.0 % (docs/ARCHITECTURE.md, "CAN").
  for (const BusReport::Bus& bus : r.buses) {
    EXPECT_GT(bus.load, 0.55);
    EXPECT_LT(bus.load, 0.65);
  }
  EXPECT_FALSE(r.latency_p99_s.has_value());  // lock-step has no latency to measure
  std::printf("[figure] bus path (virtual, lock-step, 3 FD buses, 3 s): measured loads %.1f%% %.1f%% %.1f%%, %llu frames from the plant, "
              "%llu from the firmware\n",
              100 * r.buses[0].load, 100 * r.buses[1].load, 100 * r.buses[2].load, static_cast<unsigned long long>(r.frames_sent_by_plant),
              static_cast<unsigned long long>(f.frames_sent));
}


// The local bus refuses what it cannot do: real time (it has no wall clock), faults, a proxy.
TEST(Walk, TheLocalBusRefusesRealTimeFaultsAndAProxy) {
  WalkSpec local;
  local.duration_s = 0.01;
  WalkSpec real_time = local;
  real_time.bus.real_time = true;
  EXPECT_THROW(run_walk(real_time), std::invalid_argument);
  WalkSpec faulty = local;
  faulty.bus.faults.loss = 0.1;
  EXPECT_THROW(run_walk(faulty), std::invalid_argument);
  WalkSpec proxied = local;
  proxied.bus.firmware_can_url = "virtual:x";
  EXPECT_THROW(run_walk(proxied), std::invalid_argument);
}

// A touchdown is a step: contact regained after at least kMinSwing_s (20 ms) off the ground.
// The default walk (the shipped policy) puts legs 3 and 4 down and up a few ticks at a time in
// stance; counted as touchdowns, that was 17-18 in 9 cycles. It is chatter, reported apart, and
// every foot steps exactly once a cycle.
TEST(Walk, ATouchdownIsAStepAndChatterIsReportedApart) {
  WalkSpec spec;
  spec.policy = std::make_shared<const fw::QuantisedPolicy>(fw::load_policy_blob(BOOGIE_DEFAULT_POLICY));
  const WalkSummary s = run_walk(spec).summary;
  ASSERT_FALSE(s.done_reason.has_value());
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    EXPECT_GE(s.touchdowns_per_cycle[leg], 0.9) << "leg " << leg + 1;
    EXPECT_LE(s.touchdowns_per_cycle[leg], 1.1) << "leg " << leg + 1;
    EXPECT_GE(s.touchdowns[leg], 8) << "leg " << leg + 1;  // 9 cycles after the first second
    EXPECT_LE(s.touchdowns[leg], 10) << "leg " << leg + 1;
  }
  // Measured: 8 and 9 brief losses of contact on the rear legs, none on 2 and 5.
  EXPECT_GE(s.contact_chatter[2] + s.contact_chatter[3], 10);
  EXPECT_EQ(s.contact_chatter[1] + s.contact_chatter[4], 0);
  std::printf("[figure] shipped policy, earth, 10 s: touchdowns %d %d %d %d %d %d in %.1f cycles, contact chatter %d %d %d %d %d %d\n",
              s.touchdowns[0], s.touchdowns[1], s.touchdowns[2], s.touchdowns[3], s.touchdowns[4], s.touchdowns[5], s.gait_cycles,
              s.contact_chatter[0], s.contact_chatter[1], s.contact_chatter[2], s.contact_chatter[3], s.contact_chatter[4],
              s.contact_chatter[5]);
}

// With the shipped policy running in the firmware (20 Hz, int16), the virtual bus with the
// firmware's thread still gives the local bus's numbers: the node ticks once every frame of the
// tick has come, so the policy observes the same values on both paths.
TEST(Walk, ThePolicyInTheFirmwareActsAlikeOnEveryPath) {
  WalkSpec local;
  local.duration_s = 2.0;
  local.policy = std::make_shared<const fw::QuantisedPolicy>(fw::load_policy_blob(BOOGIE_DEFAULT_POLICY));
  WalkSpec over_bus = local;
  over_bus.bus.can_url.clear();
  const WalkResult a = run_walk(local);
  const WalkResult b = run_walk(over_bus);
  EXPECT_EQ(a.summary.distance_m, b.summary.distance_m);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) ASSERT_EQ(a.trace[i].q_ref_rad, b.trace[i].q_ref_rad) << "tick " << i;
  // And the policy does act: its walk is not the fixed CPG's.
  WalkSpec fixed = local;
  fixed.policy.reset();
  EXPECT_NE(run_walk(fixed).summary.distance_m, a.summary.distance_m);
}

// The firmware's view (and so the training environment's observation) is what its node decoded
// of the plant nodes' frames: the wire's value of each reading, the IMU's only every 4th tick.
// Taking it sends the tick's frames once: the walk, its frames and its summary are the same as
// without.
TEST(Walk, TheFirmwareViewIsWhatTheNodeDecodes) {
  WalkSpec spec;
  spec.duration_s = 0.05;
  const WalkResult plain = run_walk(spec);
  Walk walk(spec);
  const auto wire = [](double v, double lsb) { return can::dequantize(can::quantize<std::int16_t>(v, lsb), lsb); };
  std::array<double, 3> last_rpy{};
  int ticks = 0;
  do {
    const plant::SensorReadings r = walk.reading();
    const FirmwareView v = walk.firmware_view();
    const FirmwareView again = walk.firmware_view();  // the same tick: nothing sent again
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      ASSERT_EQ(v.joints.q_rad[j], wire(r.q_rad[j], can::kAngleLsb_rad)) << ticks;
      ASSERT_EQ(v.joints.qd_rad_s[j], wire(r.qd_rad_s[j], can::kRateLsb_rad_s)) << ticks;
      ASSERT_EQ(v.body.tau_Nm[j], wire(r.tau_Nm[j], can::kTorqueLsb_Nm)) << ticks;
      ASSERT_EQ(again.joints.q_rad[j], v.joints.q_rad[j]);
    }
    ASSERT_EQ(v.body.contact, r.foot_contact) << ticks;
    if (ticks % 4 == 0) {
      for (int k = 0; k < 3; ++k) ASSERT_EQ(v.body.rpy_rad[static_cast<std::size_t>(k)], wire(r.rpy_rad[k], can::kAngleLsb_rad)) << ticks;
      last_rpy = v.body.rpy_rad;
    } else {
      ASSERT_EQ(v.body.rpy_rad, last_rpy) << ticks;  // the last IMU frames' until the next
    }
    ++ticks;
  } while (walk.tick());
  const WalkResult viewed = walk.finish();
  EXPECT_EQ(viewed.summary.distance_m, plain.summary.distance_m);
  expect_same_trace(viewed, plain);
  EXPECT_EQ(viewed.summary.bus->frames_sent_by_plant, plain.summary.bus->frames_sent_by_plant);
  EXPECT_EQ(viewed.summary.bus->firmware->node.frames, plain.summary.bus->firmware->node.frames);
  EXPECT_EQ(viewed.summary.bus->firmware->node.rejected, 0U);
}

// Real time: the plant keeps the wall clock and the virtual bus the frames' transmission times,
// so no tick's commands can come back sooner than the wire allows. How far above that floor the
// latencies sit depends on the machine (tests/bench/bus_bench measures them); what share of ticks
// misses its deadline or starts late is bounded. ctest runs this test alone (RUN_SERIAL,
// tests/CMakeLists.txt), so its load is its own: the plant, the bus's server and the firmware on
// the 2 cores. Measured so, in 1,000 ticks: 9-13 deadline misses in every run (release and
// ASan). Plant overruns were 0-5 in most runs, but 128 and 203 in two of about fifteen: once a
// hiccup of the machine puts the plant behind, it catches up by only about 0.25 ms a tick (a
// tick's commands take 0.65 ms of its 1 ms), so a 30 ms stall costs about 120 late ticks. Hence
// the overrun bound of 50 %. A plant that cannot keep real time is late on every tick. Beside
// another test the misses reach 23 % and the overruns 100 %. Under TSan the plant runs behind the
// wall clock from the first tick (999 overruns, 1-8 % misses alone): the TSan build runs the test
// for its races, not its timing.
#if defined(__SANITIZE_THREAD__)
constexpr bool kKeepsRealTime = false;
#else
constexpr bool kKeepsRealTime = true;
#endif
constexpr double kMaxDeadlineMissShare = 0.05;
constexpr double kMaxPlantOverrunShare = 0.50;

TEST(Walk, RealTimeModeKeepsTheWallClockAndTheWiresTimes) {
  WalkSpec spec;
  spec.duration_s = 1.0;
  spec.bus.can_url.clear();  // a virtual bus served here, the firmware in its thread
  spec.bus.real_time = true;
  const WalkResult w = run_walk(spec);
  EXPECT_GE(w.summary.wall_time_s, 1.0);
  ASSERT_TRUE(w.summary.bus.has_value());
  const BusReport& r = *w.summary.bus;
  ASSERT_TRUE(r.latency_p50_s.has_value());
  // The floor on the busiest bus (can1): SYNC, its six servo feedback frames, then its two leg
  // commands, back to back at 1/5 Mbit/s.
  const bus::BusSpec& can1 = spec.bus.topology.buses.at(1);
  const double feedback_s = bus::fd_frame_s(can::fd_frame_length(8), can1.nominal_bps, can1.data_bps);
  const double floor_s = bus::fd_frame_s(can::fd_frame_length(6), can1.nominal_bps, can1.data_bps) + 8 * feedback_s;
  EXPECT_GE(*r.latency_p50_s, floor_s);
  EXPECT_GE(*r.latency_p99_s, *r.latency_p50_s);
  EXPECT_GE(*r.latency_max_s, *r.latency_p99_s);
  const double ticks = spec.duration_s * spec.control.rate_hz;
  if (kKeepsRealTime) {
    EXPECT_LE(r.deadline_misses, kMaxDeadlineMissShare * ticks);
    EXPECT_LE(r.plant_overruns, kMaxPlantOverrunShare * ticks);
  }
  EXPECT_GT(w.summary.distance_m, 0.0);
  std::printf("[figure] real-time walk (virtual bus, 1 s): latency p50 %.0f us, p99 %.0f us, max %.0f us (floor %.0f us), %u deadline misses, "
              "%u plant overruns\n",
              *r.latency_p50_s * 1e6, *r.latency_p99_s * 1e6, *r.latency_max_s * 1e6, floor_s * 1e6, r.deadline_misses, r.plant_overruns);
}

}  // namespace
}  // namespace boogie::walk

namespace boogie::walk {
namespace {

// The torque checks can fail. An over-limit torque planted through the firmware's test seam
// (fw::TestSeam) fails the check where it was planted, while the plant's applied torque, which
// the checks read before issue 19, still sits within the limit.
constexpr int kPlantedTick = 500;
constexpr std::size_t kPlantedJoint = 4;  // leg 2's knee

WalkSpec planted_walk(const std::string& can_url) {
  WalkSpec spec;
  spec.duration_s = 1.0;
  spec.bus.can_url = can_url;
  return spec;
}

TEST(TorqueLimit, AnOverLimitControllerTorqueFailsTheControllerCheck) {
  for (const std::string& url : {kLocalBusUrl, std::string()}) {  // the local bus, and the virtual bus with the firmware's thread
    WalkSpec spec = planted_walk(url);
    spec.bus.firmware_test_seam.torques = [](std::uint32_t tick, std::array<double, robot::kNumJoints>& tau_Nm) {
      if (tick == kPlantedTick) tau_Nm[kPlantedJoint] = 12.5;
    };
    const WalkSummary s = run_walk(spec).summary;
    ASSERT_TRUE(s.max_abs_controller_torque_Nm.has_value());
    EXPECT_EQ(*s.max_abs_controller_torque_Nm, 12.5);
    EXPECT_NONFATAL_FAILURE(test::expect_torque_within_limit(s), "controller torque before quantisation beyond the limit");
    // The wire's encoder clamps it, and the plant applies at most the limit: blind checks.
    EXPECT_LE(s.max_abs_command_torque_Nm, robot::kServoTorqueLimit_Nm);
    EXPECT_LE(s.max_abs_torque_Nm, robot::kServoTorqueLimit_Nm);
  }
}

TEST(TorqueLimit, AnOverLimitCommandFrameFailsTheCommandFrameCheck) {
  for (const std::string& url : {kLocalBusUrl, std::string()}) {  // the local bus, and the virtual bus with the firmware's thread
    WalkSpec spec = planted_walk(url);
    spec.bus.firmware_test_seam.frames = [](std::uint32_t tick, std::array<can::Frame, robot::kNumLegs>& commands) {
      if (tick == kPlantedTick) test::set_command_torque(commands[kPlantedJoint / robot::kJointsPerLeg], kPlantedJoint % robot::kJointsPerLeg, 12000);
    };
    const WalkSummary s = run_walk(spec).summary;
    EXPECT_DOUBLE_EQ(s.max_abs_command_torque_Nm, 12.0) << url;
    ASSERT_TRUE(s.bus.has_value());
    EXPECT_EQ(s.bus->plant_rejected, 0U) << url;  // a frame the servos accepted
    EXPECT_NONFATAL_FAILURE(test::expect_torque_within_limit(s), "command frame torque beyond the limit");
    EXPECT_LE(*s.max_abs_controller_torque_Nm, robot::kServoTorqueLimit_Nm);
    EXPECT_LE(s.max_abs_torque_Nm, robot::kServoTorqueLimit_Nm);  // the plant's clamp hides it
  }
}

}  // namespace
}  // namespace boogie::walk
