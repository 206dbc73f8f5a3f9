// A host commanding the walk over the bus (issue 21): its frames go out with the plant's, the
// firmware's mode machine and stride map obey them. Each scenario asserts where a fault would
// show: the CG's motion, the feet, and for the e-stop the command frames in the bus's log.
// Mostly without a policy (the bare CPG); stopping and the host's silence also with the shipped,
// command-conditioned policy, whose tracking `boogie eval` checks (ShippedPolicy.*).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "boogie/fw/policy_blob.hpp"
#include "boogie/walk/walk.hpp"

namespace boogie::walk {
namespace {

using host::Action;

WalkSpec commanded(const std::vector<host::Segment>& script, double duration_s) {
  WalkSpec spec;
  spec.duration_s = duration_s;
  auto plan = std::make_shared<host::HostPlan>();
  plan->script = script;
  spec.host = plan;
  return spec;
}

host::Segment at(double t_s, double vx, double wz, Action a = Action::kWalk) { return {t_s, {a, core::Gait::kTripod, vx, wz}}; }

/// The CG's planar speed over the 50 ms before sample i [m/s].
double speed(const std::vector<WalkSample>& trace, std::size_t i) {
  const WalkSample& a = trace[i - 50];
  const WalkSample& b = trace[i];
  return std::hypot(b.position_m[0] - a.position_m[0], b.position_m[1] - a.position_m[1]) / (b.t_s - a.t_s);
}

/// The first time from `from_s` on after which the CG stays below 0.01 m/s with every foot down
/// up to `until_s`; a negative value if it never does.
double stands_from(const std::vector<WalkSample>& trace, double from_s, double until_s) {
  double since = -1.0;
  for (std::size_t i = 50; i < trace.size(); ++i) {
    const WalkSample& s = trace[i];
    if (s.t_s < from_s || s.t_s > until_s) continue;
    const bool still = speed(trace, i) < 0.01 && std::all_of(s.contact.begin(), s.contact.end(), [](bool c) { return c; });
    if (!still) since = -1.0;
    else if (since < 0.0) since = s.t_s;
  }
  return since;
}

/// The shipped policy, as the firmware loads it.
std::shared_ptr<const fw::QuantisedPolicy> shipped_policy() {
  return std::make_shared<const fw::QuantisedPolicy>(fw::load_policy_blob(BOOGIE_DEFAULT_POLICY));
}

/// The seeds the shipped policy is judged on (training never used them).
constexpr std::uint64_t kFirstUnseenSeed = 5000;
constexpr std::uint64_t kUnseenSeeds = 20;

/// `script` for `duration_s`, with `policy` (null: the bare CPG) and, with a policy, the sensor
/// noise of `seed` (as the policy's evaluation).
WalkSpec scenario(const std::vector<host::Segment>& script, double duration_s, const std::shared_ptr<const fw::QuantisedPolicy>& policy,
                  std::uint64_t seed) {
  WalkSpec spec = commanded(script, duration_s);
  if (policy) spec.sensors = plant::SensorConfig::realistic(seed);
  spec.policy = policy;
  return spec;
}

const char* who(const WalkSpec& spec) { return spec.policy ? "shipped policy" : "bare CPG"; }

/// Stopped after 0.3 m/s: the seconds from the zero command until it stands (the caller's bounds).
double zero_command_after_full_speed(const std::shared_ptr<const fw::QuantisedPolicy>& policy, std::uint64_t seed) {
  const WalkSpec spec = scenario({at(0, 0.3, 0), at(4, 0, 0)}, 6.0, policy, seed);
  const WalkResult r = run_walk(spec);
  EXPECT_FALSE(r.summary.fell) << seed;
  EXPECT_EQ(r.summary.command_tracking.size(), 2U) << seed;
  if (r.summary.fell || r.summary.command_tracking.size() != 2U) return -1.0;
  EXPECT_GT(*r.summary.command_tracking[0].vx_mean_mps, 0.25) << seed;  // it was walking
  const double stood = stands_from(r.trace, 4.0, 6.0);
  std::printf("[figure] zero command after 0.3 m/s (%s, seed %llu): below 0.01 m/s with six feet down %.3f s after it\n", who(spec),
              static_cast<unsigned long long>(seed), stood - 4.0);
  EXPECT_GT(stood, 0.0) << seed;
  EXPECT_LE(stood - 4.0, 1.0) << seed;
  EXPECT_GE(stood - 4.0, 0.1) << seed;  // not at once: it was moving at 0.3 m/s
  return stood - 4.0;
}

TEST(Commands, AZeroCommandAfterFullSpeedStopsTheRobotWithinASecondAndItStands) { zero_command_after_full_speed(nullptr, 1); }

/// Silent from 3 s to 5 s: the seconds from its last frame until the robot stands.
double silent_host(const std::shared_ptr<const fw::QuantisedPolicy>& policy, std::uint64_t seed) {
  const WalkSpec spec = scenario({at(0, 0.2, 0), at(3, 0.2, 0, Action::kSilent), at(5, 0.2, 0)}, 8.0, policy, seed);
  const WalkResult r = run_walk(spec);
  EXPECT_FALSE(r.summary.fell) << seed;
  const double stood = stands_from(r.trace, 3.0, 5.0);
  std::printf("[figure] host silent (%s, seed %llu): stands %.3f s after its last frame\n", who(spec), static_cast<unsigned long long>(seed),
              stood - 3.0);
  EXPECT_GT(stood, 0.0) << seed;
  EXPECT_LE(stood - 3.0, 0.5) << seed;
  EXPECT_GE(stood - 3.0, core::MotionConfig{}.host_timeout_s) << seed;  // not before the timeout
  EXPECT_EQ(r.summary.command_tracking.size(), 3U) << seed;
  if (r.summary.command_tracking.size() == 3U) {
    EXPECT_NEAR(*r.summary.command_tracking[2].vx_mean_mps, 0.2, 0.03) << seed;  // walking again
  }
  EXPECT_TRUE(r.summary.bus && r.summary.bus->firmware);
  if (r.summary.bus && r.summary.bus->firmware) {
    EXPECT_EQ(r.summary.bus->firmware->node.safe_entries, 0U) << seed;  // it stood powered, not SAFE
  }
  return stood - 3.0;
}

TEST(Commands, AHostSilentForTheTimeoutStandsWithinHalfASecondAndWalksWhenItSpeaksAgain) { silent_host(nullptr, 1); }

/// An e-stop at 2 s while walking: the seconds from the e-stop to the last enabled command frame
/// in the bus's candump logs (negative: none after it).
double estop_while_walking(const std::shared_ptr<const fw::QuantisedPolicy>& policy, std::uint64_t seed) {
  const auto dir = std::filesystem::temp_directory_path() / ("boogie-estop-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  WalkSpec spec = scenario({at(0, 0.2, 0), at(2, 0.2, 0, Action::kEStop)}, 2.5, policy, seed);
  spec.done.trunk_contact = spec.done.leg_contact = false;  // limp, it sinks onto its trunk
  spec.done.min_cg_height_m = -1.0;
  spec.bus.log_dir = dir.string();
  run_walk(spec);
  // candump lines "(t) can0 ID##F<data>": the e-stop (0x001), then each leg command's enable bit
  // (byte 1, bit 4). Legs 1-2 are on can0, 3-4 on can1, 5-6 on can2.
  const auto first_estop_s = [&] {
    std::ifstream log(dir / "can0.log");
    for (std::string line; std::getline(log, line);) {
      if (line.find(" 001##") != std::string::npos) return std::stod(line.substr(1, line.find(')') - 1));
    }
    return -1.0;
  }();
  double last_enabled_s = 0.0;
  int disabled_after = 0;
  for (const char* bus : {"can0", "can1", "can2"}) {
    std::ifstream log(dir / (std::string(bus) + ".log"));
    for (std::string line; std::getline(log, line);) {
      const auto id = line.find(" 10");
      if (id == std::string::npos || line.compare(id + 4, 2, "##") != 0) continue;  // leg commands 0x100-0x105
      const double t = std::stod(line.substr(1, line.find(')') - 1));
      const std::string data = line.substr(id + 7);  // after the FD flags digit
      const bool enabled = (std::stoi(data.substr(2, 2), nullptr, 16) & 0x10) != 0;
      if (enabled) last_enabled_s = std::max(last_enabled_s, t);
      if (!enabled && t > first_estop_s) ++disabled_after;
    }
  }
  std::filesystem::remove_all(dir);
  std::printf("[figure] e-stop (%s, seed %llu): last enabled command %.6f s, e-stop %.6f s: %.3f ms\n", who(spec),
              static_cast<unsigned long long>(seed), last_enabled_s, first_estop_s, (last_enabled_s - first_estop_s) * 1e3);
  EXPECT_GT(first_estop_s, 1.99) << seed;
  EXPECT_LT(last_enabled_s - first_estop_s, 0.003) << seed;
  EXPECT_GT(last_enabled_s, 1.9) << seed;  // it was walking, enabled, up to the e-stop
  EXPECT_GE(disabled_after, 6 * 450) << seed;  // every leg disabled on every tick after it
  return last_enabled_s - first_estop_s;
}

TEST(Commands, AnEStopWhileWalkingDisablesEveryCommandFrameWithinThreeMs) { estop_while_walking(nullptr, 1); }

// The shipped policy on the 20 seeds it is judged on: it stops, stands on the host's silence and
// obeys the e-stop within the same bounds as the bare CPG.
TEST(Commands, TheShippedPolicyStopsStandsOnSilenceAndObeysTheEStopOnEveryUnseenSeed) {
  const auto policy = shipped_policy();
  double stop_worst = 0.0, silent_worst = 0.0, estop_worst = -1.0;
  for (std::uint64_t seed = kFirstUnseenSeed; seed < kFirstUnseenSeed + kUnseenSeeds; ++seed) {
    stop_worst = std::max(stop_worst, zero_command_after_full_speed(policy, seed));
    silent_worst = std::max(silent_worst, silent_host(policy, seed));
    estop_worst = std::max(estop_worst, estop_while_walking(policy, seed));
  }
  std::printf("[figure] shipped policy, %llu unseen seeds: stands at most %.3f s after the zero command, %.3f s after the host's last frame; "
              "the last enabled command frame %.3f ms after the e-stop\n",
              static_cast<unsigned long long>(kUnseenSeeds), stop_worst, silent_worst, estop_worst * 1e3);
}

TEST(Commands, ItWalksBackwardsAndTurnsOnTheSpotAroundItsStart) {
  const WalkResult back = run_walk(commanded({at(0, -0.1, 0)}, 6.0));
  EXPECT_FALSE(back.summary.fell);
  EXPECT_NEAR(*back.summary.command_tracking[0].vx_mean_mps, -0.1, 0.03);
  // A full turn at 0.5 rad/s: 12.6 s, after the settling.
  const WalkResult turn = run_walk(commanded({at(0, 0, 0.5)}, 14.0));
  ASSERT_FALSE(turn.summary.fell);
  double farthest = 0.0;
  for (const WalkSample& s : turn.trace) farthest = std::max(farthest, std::hypot(s.position_m[0] - turn.trace[0].position_m[0], s.position_m[1] - turn.trace[0].position_m[1]));
  std::printf("[figure] turning on the spot at 0.5 rad/s: %.2f rad in 14 s, the CG at most %.3f m from its start; wz error %.3f rad/s\n",
              turn.summary.heading_change_rad, farthest, *turn.summary.command_tracking[0].wz_rms_error_rad_s);
  EXPECT_GT(turn.summary.heading_change_rad, 2.0 * robot::kPi);
  EXPECT_LT(farthest, 0.1);
  EXPECT_LT(*turn.summary.command_tracking[0].wz_rms_error_rad_s, 0.05);
}

TEST(Commands, ForwardSpeedTracksTheCommandPerCycle) {
  for (double vx : {0.1, 0.2}) {
    const WalkResult r = run_walk(commanded({at(0, vx, 0)}, 8.0));
    const CommandTracking& t = r.summary.command_tracking.at(0);
    std::printf("[figure] vx %.2f m/s: %.3f m/s over %d cycles, RMS error %.4f m/s\n", vx, *t.vx_mean_mps, t.cycles, *t.vx_rms_error_mps);
    EXPECT_FALSE(r.summary.fell);
    EXPECT_GE(t.cycles, 6);
    EXPECT_LE(t.cycles, 7);
    EXPECT_LT(*t.vx_rms_error_mps, 0.03);
  }
}

TEST(Commands, ASquareMissionOfTwoMetresReturnsToItsStart) {
  WalkSpec spec;
  spec.duration_s = 60.0;
  auto plan = std::make_shared<host::HostPlan>();
  plan->mission = std::vector<std::pair<double, double>>{{2, 0}, {2, 2}, {0, 2}, {0, 0}};
  spec.host = plan;
  const WalkResult r = run_walk(spec);
  ASSERT_TRUE(r.summary.mission);
  const MissionReport& m = *r.summary.mission;
  std::printf("[figure] 2 m square: %zu of 4 waypoints, end error %.3f m, path error RMS %.3f m max %.3f m\n", m.reached, m.end_error_m,
              m.path_error_rms_m, m.path_error_max_m);
  EXPECT_FALSE(r.summary.fell);
  EXPECT_TRUE(m.all_reached);
  EXPECT_EQ(m.reached, 4U);
  EXPECT_LT(m.end_error_m, 0.2);
  EXPECT_LT(m.path_error_max_m, 0.3);
  EXPECT_GT(r.summary.heading_change_rad, 1.4 * robot::kPi);  // three corners turned, at least
}

}  // namespace
}  // namespace boogie::walk

namespace boogie::walk {
namespace {

// The energy figures (issue 22): the joints' work Σ|τ·q̇|·dt after the settling second, checked
// against the trace's own torques and angles (q̇ as the angles' difference per tick), its mean
// power, and the cost of transport E / (m·g·d); none when the robot does not travel.
TEST(Energy, TheCostOfTransportIsTheJointsWorkPerWeightAndDistance) {
  const WalkResult r = run_walk(commanded({at(0, 0.2, 0)}, 5.0));
  ASSERT_FALSE(r.summary.fell);
  const double settle_s = WalkSpec{}.settle_s;
  double work_J = 0.0;
  for (std::size_t i = 1; i < r.trace.size(); ++i) {
    if (r.trace[i].t_s <= settle_s + 1e-9) continue;
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      work_J += std::abs(r.trace[i].tau_Nm[j] * (r.trace[i].q_rad[j] - r.trace[i - 1].q_rad[j]));
    }
  }
  std::printf("[figure] 0.2 m/s for 5 s: %.2f J at the joints (from the trace %.2f J), %.2f W, cost of transport %.3f\n",
              r.summary.mechanical_energy_J, work_J, r.summary.mean_mechanical_power_W, r.summary.cost_of_transport.value_or(-1.0));
  EXPECT_NEAR(r.summary.mechanical_energy_J, work_J, 0.03 * work_J);  // the rate at the tick's end against the tick's mean rate
  EXPECT_NEAR(r.summary.mean_mechanical_power_W, r.summary.mechanical_energy_J / (5.0 - settle_s), 1e-9);
  ASSERT_TRUE(r.summary.cost_of_transport.has_value());
  // Measured 1.57 (8.74 W at 0.2 m/s, a 2.8 kg robot); legged robots of this size: about 1 to 3.
  EXPECT_GT(*r.summary.cost_of_transport, 1.0);
  EXPECT_LT(*r.summary.cost_of_transport, 2.5);
  const WalkResult still = run_walk(commanded({at(0, 0.0, 0)}, 3.0));
  EXPECT_FALSE(still.summary.cost_of_transport.has_value());
  EXPECT_LT(still.summary.mean_mechanical_power_W, 0.05);
}

}  // namespace
}  // namespace boogie::walk
