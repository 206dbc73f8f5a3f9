// The firmware's one tick (core::FirmwareRunner) against a CAN driver: what it reads, what it
// sends and on which bus.
#include <cstdint>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "vector_can.hpp"

#include "boogie/common/can/protocol.hpp"
#include "boogie/common/can/quantize.hpp"
#include "boogie/core/firmware_runner.hpp"

namespace boogie::core {
namespace {

using test::VectorCan;

CpgInput<double> tripod_input() {
  CpgInput<double> in{1.0, {}};
  for (double& t : in.theta_hk_rad) t = aligned_theta_hk_rad(gait_pattern(Gait::kTripod).duty_factor);
  return in;
}

/// Two buses: legs 1-3 on the first, 4-6 on the second.
BusWiring two_buses() {
  BusWiring w;
  w.buses = 2;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) w.leg_bus[leg] = leg < 3 ? 0 : 1;
  return w;
}

TEST(FirmwareRunner, EachStepReadsTheFramesAndSendsTheSixCommandsOnTheirBusesAndTheHeartbeatOnEvery) {
  FirmwareRunner<double> runner(FirmwareNodeConfig{}, two_buses(), ControllerConfig{}, Gait::kTripod, tripod_input());
  std::array<can::E2eSender, robot::kNumJoints> tx{};
  VectorCan can;
  for (std::uint32_t k = 0; k < 201; ++k) {
    can.inbox.clear();
    can.next = 0;
    can.sent.clear();
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      can.inbox.emplace_back(can::encode(can::ServoFeedback{static_cast<std::uint8_t>(j), can::kServoEnabled, 100, 0, 0}, tx[j]), j / 9);
    }
    const auto step = runner.step(can);
    ASSERT_EQ(step.tick, k);  // no SYNC: the node's own clock
    ASSERT_EQ(step.intake.frames, robot::kNumJoints);
    const bool heartbeat = k % 100 == 0;
    ASSERT_EQ(can.sent.size(), robot::kNumLegs + (heartbeat ? 2U : 0U)) << k;
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const auto& [f, bus] = can.sent[leg];
      can::LegCommand c;
      ASSERT_TRUE(can::decode(f, c));
      EXPECT_EQ(c.leg, leg);
      EXPECT_EQ(bus, leg < 3 ? 0U : 1U);
      EXPECT_TRUE(c.enable);
      for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) EXPECT_EQ(c.tau[j], can::torque_command(runner.output().tau_Nm[leg * 3 + j]));
    }
    if (heartbeat) {
      EXPECT_EQ(can.sent[6].first.id, can::heartbeat_id(can::Node::kFirmware));
      EXPECT_EQ(can.sent[6].second, 0U);
      EXPECT_EQ(can.sent[7].second, 1U);
      EXPECT_EQ(can.sent[6].first.data, can.sent[7].first.data);  // one frame, one counter, on every bus
    }
  }
  EXPECT_EQ(runner.node().counters().ticks, 201U);
  EXPECT_EQ(runner.node().counters().rejected, 0U);
}

TEST(FirmwareRunner, AReceiveTakesABoundedNumberOfFramesAndLeavesTheRest) {
  FirmwareRunner<double> runner(FirmwareNodeConfig{}, BusWiring{}, ControllerConfig{}, Gait::kTripod, tripod_input());
  VectorCan can;
  can::Frame stranger;
  stranger.id = 0x555;
  stranger.len = 8;
  for (std::uint32_t i = 0; i < kMaxFramesPerReceive + 10; ++i) can.inbox.emplace_back(stranger, 0);
  EXPECT_EQ(runner.receive(can).frames, kMaxFramesPerReceive);
  EXPECT_EQ(runner.receive(can).frames, 10U);
  EXPECT_EQ(runner.node().counters().unexpected, kMaxFramesPerReceive + 10);
}

TEST(FirmwareRunner, TheProbeSeesThePolicysSliceOnlyWhereThereIsOneAndTheCommandsMade) {
  FirmwareRunner<double> runner(FirmwareNodeConfig{}, BusWiring{}, ControllerConfig{}, Gait::kTripod, tripod_input());
  VectorCan can;
  std::vector<TickStage> stages;
  runner.step(can, [&](TickStage s) { stages.push_back(s); });
  EXPECT_EQ(stages, std::vector<TickStage>{TickStage::kCommandsMade});
}

}  // namespace
}  // namespace boogie::core
