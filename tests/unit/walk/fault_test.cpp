// The fault-injection campaign (issue 8): the walk over the lock-step virtual bus, the firmware in
// its thread, with faults injected into what the buses carry (bus/faults.hpp). Each scenario
// checks the firmware's expected reaction: never beyond ±10 N·m, SAFE within its timeout when
// its data goes stale, back to OPERATIONAL when the data returns, no fall at ≤ 20 % random loss,
// every corruption detected. Each prints its figures ([figure] lines; docs/ARCHITECTURE.md,
// "Fault injection", tabulates them).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "boogie/bus/faults.hpp"
#include "boogie/walk/walk.hpp"
#include "torque_limit.hpp"

namespace boogie::walk {
namespace {

constexpr double kRateHz = 1000.0;

WalkSpec bus_walk(double duration_s, const bus::FaultPlan& faults) {
  WalkSpec spec;
  spec.duration_s = duration_s;
  spec.bus.can_url.clear();  // a virtual bus served here (it injects the faults)
  spec.bus.faults = faults;
  return spec;
}

struct Outcome {
  WalkSummary summary;
  BusReport bus;
  bus::FaultCounters faults;  ///< summed over the buses
};

Outcome walk_with(const WalkSpec& spec) {
  WalkResult r = run_walk(spec);
  Outcome o{r.summary, r.summary.bus.value_or(BusReport{}), {}};
  for (const BusReport::Bus& b : o.bus.buses) o.faults += b.faults;
  return o;
}

const fw::FirmwareReport& firmware(const Outcome& o) {
  static const fw::FirmwareReport none{};
  return o.bus.firmware ? *o.bus.firmware : none;
}

/// The first tick at or after `from` on which the firmware entered `state`, if any.
std::optional<std::uint32_t> first_change(const Outcome& o, core::FirmwareState state, std::uint32_t from) {
  for (const auto& c : firmware(o).state_changes) {
    if (c.state == state && c.tick >= from) return c.tick;
  }
  return std::nullopt;
}

/// The longest time the firmware stayed SAFE [ticks], and the first tick it entered SAFE after tick 0.
struct SafeSpells {
  std::uint32_t longest = 0;
  std::optional<std::uint32_t> first_after_start;
};
SafeSpells safe_spells(const Outcome& o) {
  SafeSpells s;
  const auto& changes = firmware(o).state_changes;
  for (std::size_t i = 0; i < changes.size(); ++i) {
    if (changes[i].state != core::FirmwareState::kSafe) continue;
    if (changes[i].tick > 0 && !s.first_after_start) s.first_after_start = changes[i].tick;
    const std::uint32_t end = i + 1 < changes.size() ? changes[i + 1].tick : static_cast<std::uint32_t>(o.summary.sim_time_s * kRateHz);
    s.longest = std::max(s.longest, end - changes[i].tick);
  }
  return s;
}

/// The controller's torques before quantisation and every command frame the servos accepted
/// stayed within the limit (what the plant applied is clamped: it cannot show a fault).
void expect_within_limit(const Outcome& o) { test::expect_torque_within_limit(o.summary); }

/// The fault-free reference walk, once per run of the suite.
const Outcome& reference(double duration_s) {
  static std::optional<Outcome> ref;
  static double ref_duration = 0.0;
  if (!ref || ref_duration != duration_s) {
    ref = walk_with(bus_walk(duration_s, {}));
    ref_duration = duration_s;
  }
  return *ref;
}

// ---- random loss ---------------------------------------------------------------------------

struct LossCase {
  double loss;
  /// The longest SAFE spell measured (docs/ARCHITECTURE.md, "Fault injection") [ticks]; the walks
  /// are seeded, so it is the same every run, and it is the bound.
  std::uint32_t longest_safe_ticks;
};

class RandomLoss : public ::testing::TestWithParam<LossCase> {};

// Up to 20 % of every frame lost at random, over 5 s of walking after the 1 s settling: no fall,
// at least 3/4 of the fault-free distance, no torque beyond the limit, and no SAFE spell longer
// than measured (a spell under way at the end counts to the end: the firmware leaves every one).
TEST_P(RandomLoss, KeepsWalkingUpToTwentyPercentAndNeverExceedsTheLimit) {
  constexpr double kDurationS = 6.0;
  bus::FaultPlan plan;
  plan.loss = GetParam().loss;
  plan.seed = 7;
  const WalkSpec spec = bus_walk(kDurationS, plan);
  ASSERT_GE(spec.duration_s - spec.settle_s, 5.0);
  const Outcome o = walk_with(spec);
  const Outcome& ref = reference(kDurationS);
  expect_within_limit(o);
  EXPECT_FALSE(o.summary.fell) << o.summary.done_reason.value_or("");
  EXPECT_NEAR(o.summary.sim_time_s, kDurationS, 1e-9);
  const double expected_lost = plan.loss * static_cast<double>(o.bus.frames_sent_by_plant + firmware(o).frames_sent);
  EXPECT_NEAR(static_cast<double>(o.faults.lost), expected_lost, 5.0 * std::sqrt(expected_lost) + 5.0);  // the rate it was asked for
  EXPECT_GE(o.summary.distance_m, 0.75 * ref.summary.distance_m);
  EXPECT_LE(safe_spells(o).longest, GetParam().longest_safe_ticks);
  std::printf("[figure] loss %.0f%% (6 s): %llu frames lost, %u SAFE entries (longest %u ticks), %u servo timeout leg-ticks, %s, %.3f m "
              "(fault-free %.3f m), max |tau| %.2f N m from the controller, %.2f in the command frames\n",
              100.0 * plan.loss, static_cast<unsigned long long>(o.faults.lost), firmware(o).node.safe_entries, safe_spells(o).longest,
              o.bus.servo_timeout_leg_ticks, o.summary.fell ? "FELL" : "no fall", o.summary.distance_m, ref.summary.distance_m,
              o.summary.max_abs_controller_torque_Nm.value_or(-1.0), o.summary.max_abs_command_torque_Nm);
}

INSTANTIATE_TEST_SUITE_P(Faults, RandomLoss,
                         ::testing::Values(LossCase{0.01, 1}, LossCase{0.02, 1}, LossCase{0.05, 3}, LossCase{0.10, 5}, LossCase{0.20, 9}),
                         [](const ::testing::TestParamInfo<LossCase>& i) {
                           return "Loss" + std::to_string(static_cast<int>(i.param.loss * 100 + 0.5)) + "Percent";
                         });

// ---- faults that leave the data intact ------------------------------------------------------

// Duplicates are repetitions to E2E and reordered frames within a tick change nothing the
// firmware reads: the walk is the fault-free one to the last digit.
TEST(Faults, DuplicatedAndReorderedFramesChangeNothing) {
  constexpr double kDurationS = 2.0;
  bus::FaultPlan plan;
  plan.duplicate = 0.05;
  plan.reorder = 0.10;
  const Outcome o = walk_with(bus_walk(kDurationS, plan));
  const Outcome& ref = reference(kDurationS);
  // The rates asked for: 5 % of the frames duplicated (measured 3,384 of 67,763), about 10 % of
  // the neighbouring pairs swapped (4,382; it varies with the threads' timing).
  const double frames = static_cast<double>(o.bus.frames_sent_by_plant + firmware(o).frames_sent);
  EXPECT_NEAR(static_cast<double>(o.faults.duplicated), plan.duplicate * frames, 5.0 * std::sqrt(plan.duplicate * frames));
  EXPECT_GT(o.faults.reordered, 3000U);
  EXPECT_EQ(o.summary.distance_m, ref.summary.distance_m);
  EXPECT_EQ(o.summary.max_abs_torque_Nm, ref.summary.max_abs_torque_Nm);
  EXPECT_EQ(o.summary.cg_height_min_m, ref.summary.cg_height_min_m);
  // Every duplicate was rejected as a repetition, where it arrived: the last tick's too (the
  // walk's report reads what the buses carried after each side's last wait; docs/ARCHITECTURE.md,
  // "Counted to the last frame").
  EXPECT_EQ(firmware(o).node.e2e.repeated + o.bus.plant_e2e.repeated, o.faults.duplicated);
  EXPECT_EQ(firmware(o).node.safe_entries, 0U);
  std::printf("[figure] duplicate 5%% + reorder 10%%: %llu duplicates (all rejected as repetitions), %llu reordered; the walk equals "
              "the fault-free one (%.6f m)\n",
              static_cast<unsigned long long>(o.faults.duplicated), static_cast<unsigned long long>(o.faults.reordered), o.summary.distance_m);
}

// ---- corruption -----------------------------------------------------------------------------

// 1-2 flipped bits anywhere in the payload (the CRC byte included) after the CRC was computed:
// CRC-8 SAE J1850 has Hamming distance 3 over these frames, so every one must be caught.
TEST(Faults, EveryCorruptionIsDetected) {
  constexpr double kDurationS = 2.0;
  bus::FaultPlan plan;
  plan.corrupt = 0.02;
  plan.corrupt_bits = 2;
  const Outcome o = walk_with(bus_walk(kDurationS, plan));
  ASSERT_GT(o.faults.corrupted, 1000U);
  const std::uint64_t detected = firmware(o).node.e2e.crc_errors + o.bus.plant_e2e.crc_errors;
  EXPECT_EQ(detected, o.faults.corrupted);  // 0 undetected
  expect_within_limit(o);
  EXPECT_FALSE(o.summary.fell);
  std::printf("[figure] corrupt 2%% (1-2 bits): %llu corrupted deliveries, %llu detected by the CRC (%llu undetected), %s\n",
              static_cast<unsigned long long>(o.faults.corrupted), static_cast<unsigned long long>(detected),
              static_cast<unsigned long long>(o.faults.corrupted - detected), o.summary.fell ? "FELL" : "no fall");
}

// ---- delay and jitter -----------------------------------------------------------------------

// Frames late by 0.1-0.7 ms: those that would land after their tick's end are withheld from it
// and arrive in a later one, behind their successor, where E2E rejects them as out of sequence.
TEST(Faults, LateFramesAreRejectedAsOutOfSequence) {
  constexpr double kDurationS = 2.0;
  bus::FaultPlan plan;
  plan.delay_s = 0.1e-3;
  plan.jitter_s = 0.6e-3;
  const Outcome o = walk_with(bus_walk(kDurationS, plan));
  const Outcome& ref = reference(kDurationS);
  EXPECT_GT(o.faults.late, 9000U);  // measured 10,855 of 67,763 frames (seeded)
  // Each late frame that arrived came behind its successor: rejected (out of sequence, or a
  // repetition once the counter has wrapped), or accepted as the next after losses.
  EXPECT_GT(firmware(o).node.e2e.wrong_sequence + o.bus.plant_e2e.wrong_sequence, 0U);
  expect_within_limit(o);
  EXPECT_FALSE(o.summary.fell);
  EXPECT_NEAR(o.summary.distance_m, ref.summary.distance_m, 0.02 * ref.summary.distance_m);  // measured 0.425 against 0.424 m
  EXPECT_EQ(firmware(o).state, core::FirmwareState::kOperational);
  std::printf("[figure] delay 0.1 ms + jitter 0.6 ms: %llu of %llu frames late for their tick; %u SAFE entries, %s, %.3f m (fault-free %.3f m)\n",
              static_cast<unsigned long long>(o.faults.late), static_cast<unsigned long long>(o.faults.delayed),
              firmware(o).node.safe_entries, o.summary.fell ? "FELL" : "no fall", o.summary.distance_m, ref.summary.distance_m);
}

// ---- the data goes stale, then returns ------------------------------------------------------

struct StaleCase {
  const char* name;
  bus::FaultPlan plan;
  double from_s;
  double for_s;
};

class StaleData : public ::testing::TestWithParam<StaleCase> {};

// The firmware must be SAFE within its feedback timeout (3 ticks, 3 ms) of the onset, and
// OPERATIONAL again 1 tick after the data returns (docs/ARCHITECTURE.md, "Fault injection"):
// the returning frame is accepted (E2E resynchronises on a restarted sender) and the bucket is low.
TEST_P(StaleData, SafeWithinTheTimeoutAndBackWhenTheDataReturns) {
  const StaleCase& c = GetParam();
  const Outcome o = walk_with(bus_walk(c.from_s + c.for_s + 1.0, c.plan));
  expect_within_limit(o);
  const auto onset = static_cast<std::uint32_t>(c.from_s * kRateHz + 0.5);
  const auto back = static_cast<std::uint32_t>((c.from_s + c.for_s) * kRateHz + 0.5);
  const std::uint32_t timeout = core::FirmwareNodeConfig{}.feedback_timeout_ticks;
  constexpr std::uint32_t kDocumentedSafeTicks = 3;      // docs: SAFE 3 ms after data goes stale
  constexpr std::uint32_t kDocumentedRecoveryTicks = 1;  // docs: back 1 ms after it returns
  const std::optional<std::uint32_t> safe = first_change(o, core::FirmwareState::kSafe, onset);
  ASSERT_TRUE(safe.has_value()) << "never SAFE";
  EXPECT_LE(*safe - onset, kDocumentedSafeTicks) << "detected late";
  const std::optional<std::uint32_t> operational = first_change(o, core::FirmwareState::kOperational, *safe);
  ASSERT_TRUE(operational.has_value()) << "never recovered";
  EXPECT_GE(*operational, back) << "OPERATIONAL while the data was still missing";
  EXPECT_LE(*operational - back, kDocumentedRecoveryTicks) << "recovered late";
  EXPECT_EQ(firmware(o).state, core::FirmwareState::kOperational);
  std::printf("[figure] %s: SAFE %u ticks after the onset (timeout %u), OPERATIONAL %u ticks after the data returned; %s, max |tau| "
              "%.2f N m from the controller, %.2f in the command frames, %.2f applied\n",
              c.name, *safe - onset, timeout, *operational - back, o.summary.fell ? "FELL" : "no fall",
              o.summary.max_abs_controller_torque_Nm.value_or(-1.0), o.summary.max_abs_command_torque_Nm, o.summary.max_abs_torque_Nm);
}

bus::FaultPlan window_plan(std::vector<bus::FaultWindow> bus::FaultPlan::*which, std::size_t target, double from_s, double for_s) {
  bus::FaultPlan p;
  (p.*which).push_back({target, from_s, for_s});
  return p;
}

INSTANTIATE_TEST_SUITE_P(
    Faults, StaleData,
    ::testing::Values(StaleCase{"bus can2 off for 50 ms", window_plan(&bus::FaultPlan::bus_off, 2, 1.0, 0.05), 1.0, 0.05},
                      StaleCase{"babbler floods can1 for 100 ms", window_plan(&bus::FaultPlan::babble, 1, 1.0, 0.1), 1.0, 0.1},
                      StaleCase{"servo node of leg 4 off for 200 ms", window_plan(&bus::FaultPlan::servo_stop, 3, 1.0, 0.2), 1.0, 0.2}),
    [](const ::testing::TestParamInfo<StaleCase>& i) {
      std::string n;
      for (const char* p = i.param.name; *p != '\0'; ++p) {
        if (std::isalnum(static_cast<unsigned char>(*p))) n += *p;
      }
      return n;
    });

// A burst long enough to starve a bus's joints past the timeout: SAFE, then back.
TEST(Faults, BurstsTripSafeAndRecover) {
  bus::FaultPlan plan;
  plan.burst = 0.0005;
  plan.burst_frames = 150;
  plan.seed = 3;
  const Outcome o = walk_with(bus_walk(2.0, plan));
  expect_within_limit(o);
  EXPECT_GT(o.faults.lost, 150U);
  EXPECT_GT(firmware(o).node.safe_entries, 0U);
  EXPECT_EQ(firmware(o).state, core::FirmwareState::kOperational);  // every SAFE was left
  // A burst costs its bus about 5 ticks of frames; overlapping ones, E2E's resynchronisation on
  // the second frame and the bucket's drain add a few. Measured: the longest SAFE spell is 22 ms
  // (seeded: the same every run); the bound leaves 3 ms.
  EXPECT_LE(safe_spells(o).longest, 25U);
  std::printf("[figure] bursts of 150 frames (p 0.05%% a frame): %llu frames lost, %u SAFE entries (longest %u ticks), all left; %s, %.3f m\n",
              static_cast<unsigned long long>(o.faults.lost), firmware(o).node.safe_entries, safe_spells(o).longest,
              o.summary.fell ? "FELL" : "no fall", o.summary.distance_m);
}

/// Losses, corruption, duplicates, delays and a bus off: every kind whose decision is the frame's own.
bus::FaultPlan mixed_plan(std::uint64_t seed) {
  bus::FaultPlan plan;
  plan.loss = 0.05;
  plan.corrupt = 0.01;
  plan.duplicate = 0.01;
  plan.delay_s = 0.1e-3;
  plan.jitter_s = 0.6e-3;
  plan.bus_off.push_back({0, 0.5, 0.02});
  plan.seed = seed;
  return plan;
}

/// The same walk, the same fault counts on every bus (but reorders: the threads' timing), the
/// same state changes of the firmware and CRC errors caught.
void expect_same_walk(const Outcome& a, const Outcome& b) {
  EXPECT_EQ(a.summary.distance_m, b.summary.distance_m);
  EXPECT_EQ(a.summary.max_abs_torque_Nm, b.summary.max_abs_torque_Nm);
  EXPECT_EQ(a.summary.fell, b.summary.fell);
  ASSERT_EQ(a.bus.buses.size(), b.bus.buses.size());
  for (std::size_t i = 0; i < a.bus.buses.size(); ++i) {
    bus::FaultCounters x = a.bus.buses[i].faults;
    bus::FaultCounters y = b.bus.buses[i].faults;
    EXPECT_GT(x.lost, 0U) << "bus " << i;
    x.reordered = y.reordered = 0;
    EXPECT_TRUE(x == y) << "bus " << i << ": lost " << x.lost << " / " << y.lost << ", corrupted " << x.corrupted
                                                << " / " << y.corrupted << ", late " << x.late << " / " << y.late;
  }
  ASSERT_EQ(firmware(a).state_changes.size(), firmware(b).state_changes.size());
  for (std::size_t i = 0; i < firmware(a).state_changes.size(); ++i) {
    EXPECT_EQ(firmware(a).state_changes[i].tick, firmware(b).state_changes[i].tick) << "change " << i;
  }
  EXPECT_EQ(firmware(a).node.e2e.crc_errors, firmware(b).node.e2e.crc_errors);
  EXPECT_EQ(a.bus.plant_e2e.crc_errors, b.bus.plant_e2e.crc_errors);
}

// The same plan hits the same frames however the threads interleave: the same walk, counts and
// state changes (every decision is a hash of the seed and the frame's place, bus/faults.hpp).
TEST(Faults, TheSamePlanGivesTheSameWalk) {
  const bus::FaultPlan plan = mixed_plan(21);
  expect_same_walk(walk_with(bus_walk(1.5, plan)), walk_with(bus_walk(1.5, plan)));
}

// The proxy node (bus/proxy.hpp) injects what the faulty virtual bus does: the firmware on buses
// of its own, every frame carried to the plant's through the proxy, gives the same walk, the
// same fault counts and the same reactions as the faults on one virtual bus, for every kind whose
// decision is the frame's own (all at once): not bursts and reordering, which depend on the order
// frames from both sides reach one wire (bus/proxy.hpp). The VM's HIL test runs the proxy between
// vcan interfaces.
TEST(Faults, ThroughAProxyTheWalkIsTheFaultyVirtualBusOne) {
  bus::FaultPlan plan = mixed_plan(5);
  plan.babble.push_back({1, 0.8, 0.03});
  plan.servo_stop.push_back({2, 1.0, 0.1});
  const Outcome direct = walk_with(bus_walk(1.5, plan));
  WalkSpec proxied = bus_walk(1.5, plan);
  const std::string pid = std::to_string(::getpid());
  proxied.bus.can_url = "virtual:fault-test-plant-" + pid;
  proxied.bus.firmware_can_url = "virtual:fault-test-firmware-" + pid;
  const Outcome through = walk_with(proxied);
  EXPECT_FALSE(direct.bus.proxy);
  EXPECT_TRUE(through.bus.proxy);
  expect_same_walk(through, direct);
  expect_within_limit(through);
  std::printf("[figure] through the proxy (loss, corruption, duplication, delay, bus off, babble, servo stop at once): %llu lost, "
              "%llu corrupted, %llu late, %zu state changes, %.6f m: equal to the faulty virtual bus\n",
              static_cast<unsigned long long>(through.faults.lost), static_cast<unsigned long long>(through.faults.corrupted),
              static_cast<unsigned long long>(through.faults.late), firmware(through).state_changes.size(), through.summary.distance_m);
}

// The plan's text form, as `boogie walk --faults` reads it.
TEST(Faults, PlanTextRoundTripsAndBadKeysAreNamed) {
  const std::vector<std::string> names{"can0", "can1", "can2"};
  const bus::FaultPlan p = bus::parse_faults("loss=0.05,corrupt=0.01,bus-off=can1@2+0.05,servo-stop=3@1+0.2,seed=9", names);
  EXPECT_EQ(p.loss, 0.05);
  EXPECT_EQ(p.seed, 9U);
  ASSERT_EQ(p.bus_off.size(), 1U);
  EXPECT_EQ(p.bus_off[0].target, 1U);
  EXPECT_EQ(p.servo_stop[0].target, 3U);
  EXPECT_EQ(bus::to_string(bus::parse_faults(bus::to_string(p, names), names), names), bus::to_string(p, names));
  const auto message = [&](const std::string& text) {
    try {
      bus::parse_faults(text, names);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("loss=1.5").find("loss: must be in [0, 1]"), std::string::npos) << message("loss=1.5");
  EXPECT_NE(message("los=0.1").find("unknown fault 'los'"), std::string::npos);
  EXPECT_EQ(message("bus-off=can7@1+1"), "--faults bus-off: unknown bus 'can7' (can0, can1, can2, or an index)");
  EXPECT_EQ(message("bus-off=3@1+1"), "--faults bus-off: must be in [0, 2], got 3");
  EXPECT_NE(message("babble=can1").find("BUS@FROM+FOR"), std::string::npos);
}

}  // namespace
}  // namespace boogie::walk
