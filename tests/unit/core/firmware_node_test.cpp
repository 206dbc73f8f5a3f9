// The firmware as a CAN node: E2E checks, the supervisor's SAFE and E-STOPPED, recovery.
#include <array>
#include <cstdint>

#include <gtest/gtest.h>

#include "boogie/core/firmware_node.hpp"

namespace boogie::core {
namespace {

/// The plant side of a test: the eighteen servos' feedback streams.
struct Servos {
  std::array<can::E2eSender, robot::kNumJoints> tx{};
  can::Frame frame(std::size_t j, std::int16_t angle) {
    return can::encode(can::ServoFeedback{static_cast<std::uint8_t>(j), can::kServoEnabled, angle, 0, 0}, tx[j]);
  }
  void report_all(FirmwareNode<double>& fw, std::uint32_t tick) {
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) fw.on_frame(frame(j, static_cast<std::int16_t>(j)), 0, tick);
  }
  /// Every joint reports angle 7; those `corrupt(j)` picks arrive with bit `bit` of byte `byte` flipped.
  template <class Pick>
  void report_corrupting(FirmwareNode<double>& fw, std::uint32_t tick, Pick corrupt, std::size_t byte, std::uint8_t bit) {
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      can::Frame f = frame(j, 7);
      if (corrupt(j)) f.data[byte] = static_cast<std::uint8_t>(f.data[byte] ^ bit);
      fw.on_frame(f, 0, tick);
    }
  }
};

/// One tick of the firmware with a fixed torque request; whether its commands enable the servos.
bool tick(FirmwareNode<double>& fw, std::uint32_t t) {
  fw.supervise(t);
  std::array<double, robot::kNumJoints> tau{};
  tau.fill(1.5);
  const auto& frames = fw.commands(tau);
  can::LegCommand c;
  EXPECT_TRUE(can::decode(frames[0], c));
  if (c.enable) {
    EXPECT_EQ(c.tau[0], 1500);
  } else {
    EXPECT_EQ(c.tau[0], 0);  // SAFE: zero torque, servos disabled
  }
  return c.enable;
}

TEST(FirmwareNode, DecodesFeedbackIntoTheSensorsAndCommandsTheTorques) {
  FirmwareNode<double> fw;
  Servos servos;
  EXPECT_FALSE(fw.feedback_complete());
  servos.report_all(fw, 0);
  EXPECT_TRUE(fw.feedback_complete());
  EXPECT_DOUBLE_EQ(fw.sensors().q_rad[5], 5 * can::kAngleLsb_rad);
  EXPECT_TRUE(tick(fw, 0));
  EXPECT_FALSE(fw.feedback_complete());  // a new tick needs new feedback
  EXPECT_EQ(fw.state(), FirmwareState::kOperational);
}

// The tick's inputs: the joints' and feet's frames every tick, the IMU's on its ticks; what the
// policy observes comes from them (body()).
TEST(FirmwareNode, ATicksInputsAreCompleteWithItsFeetAndOnImuTicksItsImu) {
  for (std::uint32_t tick : {4U, 5U}) {
    FirmwareNode<double> fw;
    Servos servos;
    can::E2eSender sync_tx, att_tx, rate_tx;
    std::array<can::E2eSender, robot::kNumLegs> foot_tx{};
    fw.on_frame(can::encode(can::Sync{tick}, sync_tx), 0, tick);
    servos.report_all(fw, tick);
    EXPECT_TRUE(fw.feedback_complete());
    EXPECT_FALSE(fw.inputs_complete());
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      fw.on_frame(can::encode(can::Foot{static_cast<std::uint8_t>(leg), leg % 2 == 0, 100}, foot_tx[leg]), 0, tick);
    }
    EXPECT_EQ(fw.inputs_complete(), tick % 4 != 0) << tick;  // tick 4 also waits for the IMU
    can::ImuTriple att{{100, -200, 300}};
    can::ImuTriple rate{{-5, 6, 7}};
    fw.on_frame(can::encode(can::kIdImuAttitude, att, att_tx), 0, tick);
    fw.on_frame(can::encode(can::kIdImuRate, rate, rate_tx), 0, tick);
    EXPECT_TRUE(fw.inputs_complete());
    EXPECT_TRUE(fw.body().contact[0]);
    EXPECT_FALSE(fw.body().contact[1]);
    EXPECT_DOUBLE_EQ(fw.body().rpy_rad[1], -200 * can::kAngleLsb_rad);
    EXPECT_DOUBLE_EQ(fw.body().rate_rad_s[2], 7 * can::kRateLsb_rad_s);
    fw.commands({});
    EXPECT_FALSE(fw.inputs_complete());
  }
}

TEST(FirmwareNode, StaleFeedbackMeansSafeWithinTheTimeoutAndFreshFeedbackRecovers) {
  FirmwareNodeConfig config;
  config.feedback_timeout_ticks = 3;
  FirmwareNode<double> fw(config);
  Servos servos;
  std::uint32_t t = 0;
  for (; t < 10; ++t) {
    servos.report_all(fw, t);
    ASSERT_TRUE(tick(fw, t));
  }
  // Cut the feedback at tick 10 (the last arrived at tick 9).
  std::uint32_t safe_at = 0;
  for (; t < 20 && safe_at == 0; ++t) {
    if (!tick(fw, t)) safe_at = t;
  }
  EXPECT_EQ(fw.state(), FirmwareState::kSafe);
  EXPECT_EQ(safe_at, 9U + config.feedback_timeout_ticks + 1);  // the first tick past the timeout
  std::printf("[figure] feedback cut after tick 9: SAFE at tick %u (timeout %u ticks), commands zero torque and disabled\n", safe_at,
              config.feedback_timeout_ticks);
  // Restore: the first tick with every stream fresh is OPERATIONAL again.
  servos.report_all(fw, t);
  EXPECT_TRUE(tick(fw, t));
  EXPECT_EQ(fw.state(), FirmwareState::kOperational);
  EXPECT_EQ(fw.counters().safe_entries, 1U);
}

TEST(FirmwareNode, CorruptFeedbackIsRejectedAndTooMuchOfItMeansSafe) {
  FirmwareNodeConfig config;
  config.e2e_fault_limit = 10;
  FirmwareNode<double> fw(config);
  Servos servos;
  servos.report_all(fw, 0);
  ASSERT_TRUE(tick(fw, 0));
  std::uint32_t t = 1;
  int ticks_to_safe = 0;
  for (; t < 40 && fw.state() == FirmwareState::kOperational; ++t) {
    // One joint's frames arrive corrupted; the others are fine.
    servos.report_corrupting(fw, t, [](std::size_t j) { return j == 0; }, 3, 0x10);
    tick(fw, t);
    ++ticks_to_safe;
  }
  // Joint 0's feedback is never accepted: stale after 3 ticks, before the bucket (1 a tick) fills.
  EXPECT_EQ(fw.state(), FirmwareState::kSafe);
  EXPECT_EQ(ticks_to_safe, 4);
  EXPECT_GE(fw.counters().feedback_e2e.crc_errors, 4U);
  EXPECT_GE(fw.counters().rejected, 4U);
  EXPECT_DOUBLE_EQ(fw.sensors().q_rad[0], 0.0);  // the corrupt value was never used
}

TEST(FirmwareNode, AFaultRateAboveOneATickFillsTheBucket) {
  // Half the joints corrupt on alternate ticks: no stream goes stale (each is accepted every
  // other tick), but 9 faults a tick overflow the bucket (limit 10, draining 1 a tick).
  FirmwareNodeConfig config;
  config.e2e_fault_limit = 10;
  FirmwareNode<double> fw(config);
  Servos servos;
  servos.report_all(fw, 0);
  ASSERT_TRUE(tick(fw, 0));
  std::uint32_t t = 1;
  for (; t < 20 && fw.state() == FirmwareState::kOperational; ++t) {
    servos.report_corrupting(fw, t, [t](std::size_t j) { return (j + t) % 2 == 0; }, 4, 0x01);
    tick(fw, t);
  }
  EXPECT_EQ(fw.state(), FirmwareState::kSafe);
  EXPECT_EQ(t, 3U);  // 9 − 1 = 8 net a tick: over 10 at the second faulty tick
  EXPECT_EQ(fw.counters().feedback_e2e.stale, 0U);
}

TEST(FirmwareNode, EStopIsHonouredAtTheNextTickAndStays) {
  FirmwareNode<double> fw;
  Servos servos;
  can::E2eSender host;
  servos.report_all(fw, 0);
  ASSERT_TRUE(tick(fw, 0));
  fw.on_frame(can::encode(can::EStop{can::Node::kHost, 0}, host), 2, 1);
  EXPECT_EQ(fw.state(), FirmwareState::kEStopped);
  servos.report_all(fw, 1);
  EXPECT_FALSE(tick(fw, 1));  // within one tick: this tick's commands are already disabled
  for (std::uint32_t t = 2; t < 10; ++t) {
    servos.report_all(fw, t);
    EXPECT_FALSE(tick(fw, t));
  }
}

TEST(FirmwareNode, ItsHeartbeatCarriesItsStateUnderE2eProtection) {
  FirmwareNodeConfig config;
  config.feedback_timeout_ticks = 3;
  FirmwareNode<double> fw(config);
  can::E2eReceiver rx;
  const auto heard = [&](std::uint32_t t) {
    const can::Frame f = fw.heartbeat();
    EXPECT_EQ(f.id, can::heartbeat_id(can::Node::kFirmware));
    const can::E2eStatus st = rx.check(f, can::protection_id(f.id), t);
    EXPECT_TRUE(st == can::E2eStatus::kOk || st == can::E2eStatus::kFirst) << static_cast<int>(st);
    can::Heartbeat h;
    EXPECT_TRUE(can::decode(f, h));
    EXPECT_EQ(h.node, can::Node::kFirmware);
    return h.state;
  };
  EXPECT_EQ(heard(0), can::NodeState::kOperational);
  for (std::uint32_t t = 0; t < 5; ++t) tick(fw, t);  // no feedback: SAFE after the timeout
  EXPECT_EQ(heard(5), can::NodeState::kSafe);
  EXPECT_EQ(FirmwareNode<double>::kHeartbeatPeriodTicks, 100);
}

TEST(FirmwareNode, IgnoresAndCountsFramesItDoesNotRead) {
  FirmwareNode<double> fw;
  can::Frame stranger;
  stranger.id = 0x555;
  stranger.len = 8;
  fw.on_frame(stranger, 0, 0);
  can::E2eSender tx;
  fw.on_frame(can::encode(can::LegCommand{1, true, {1, 2, 3}}, tx), 0, 0);  // its own kind of frame
  EXPECT_EQ(fw.counters().unexpected, 2U);
  EXPECT_FALSE(fw.feedback_complete());
}

}  // namespace
}  // namespace boogie::core

namespace boogie::core {
namespace {

// Heartbeats are checked a tick at a time after the tick that brought them (the MCU's budget:
// docs/ARCHITECTURE.md, "The MCU port"): none in their own tick, one in each tick after, none
// lost; counters() checks what still waits.
TEST(FirmwareNode, ChecksHeartbeatsOneATickAfterTheirTickAndCountsEveryOne) {
  FirmwareNode<double> fw;
  std::array<can::E2eSender, robot::kNumLegs> tx{};
  // Tick 100 brings the six servo nodes' heartbeats; those of legs 2 and 5 are corrupted.
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    can::Frame f = can::encode(can::Heartbeat{can::servo_node(leg), can::NodeState::kOperational, 0}, tx[leg]);
    if (leg == 1 || leg == 4) f.data[2] ^= 0x10;
    fw.on_frame(f, 0, 100);
  }
  fw.supervise(100);
  EXPECT_EQ(fw.heartbeats_waiting(), 6U);  // the tick that brought them checks none
  FirmwareNode<double> drained = fw;
  EXPECT_EQ(drained.counters().rejected, 2U);  // counters() checks all that wait
  EXPECT_EQ(drained.heartbeats_waiting(), 0U);
  for (std::uint32_t t = 101; t <= 106; ++t) {
    fw.supervise(t);
    EXPECT_EQ(fw.heartbeats_waiting(), 106U - t) << "tick " << t;
  }
  const FirmwareNodeCounters& c = fw.counters();
  EXPECT_EQ(c.rejected, 2U);
  EXPECT_EQ(c.e2e.crc_errors, 2U);
  EXPECT_EQ(c.e2e.ok, 4U);
}

}  // namespace
}  // namespace boogie::core
