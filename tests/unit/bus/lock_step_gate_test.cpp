// The lock-step gate beside the firmware's node, as the Linux port runs them: frames go to both,
// withheld notices to the gate alone.
#include <array>
#include <cstdint>

#include <gtest/gtest.h>

#include "boogie/bus/lock_step_gate.hpp"
#include "boogie/common/can/protocol.hpp"
#include "boogie/core/firmware_node.hpp"

namespace boogie::bus {
namespace {

using core::FirmwareNode;
using core::FirmwareNodeConfig;
using core::FirmwareState;

/// A lock-stepped firmware's node and gate on one bus.
struct Port {
  FirmwareNode<double> node;
  LockStepGate gate{1};
  void frame(const can::Frame& f, std::size_t bus = 0) {
    gate.on_frame(f, bus);
    node.on_frame(f, bus, node.next_tick());
  }
  void withheld(std::uint16_t id) { gate.on_withheld(id, 0); }
  bool due() const { return gate.accounted(node.next_tick()); }
  /// The tick (fixed torques); whether its commands enable the servos.
  bool tick() {
    const std::uint32_t t = node.begin_tick();
    node.supervise(t);
    std::array<double, robot::kNumJoints> tau{};
    const auto& frames = node.commands(tau);
    gate.close(t);
    can::LegCommand c;
    EXPECT_TRUE(can::decode(frames[0], c));
    return c.enable;
  }
};

/// Tick `t`'s frames on bus 0, SYNC first, except the ids `withheld` picks, which come as
/// withheld notices (a lock-step bus injecting faults).
struct Tick {
  can::E2eSender sync_tx;
  std::array<can::E2eSender, robot::kNumJoints> servo_tx{};
  std::array<can::E2eSender, robot::kNumLegs> foot_tx{};
  can::Frame servo(std::size_t j) {
    return can::encode(can::ServoFeedback{static_cast<std::uint8_t>(j), can::kServoEnabled, 7, 0, 0}, servo_tx[j]);
  }
  template <class Pick>
  void send(Port& p, std::uint32_t t, Pick withheld, bool sync_lost = false) {
    if (sync_lost) {
      p.withheld(can::kIdSync);
    } else {
      p.frame(can::encode(can::Sync{t}, sync_tx));
    }
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      const can::Frame f = servo(j);
      if (withheld(f.id)) {
        p.withheld(f.id);
      } else {
        p.frame(f);
      }
    }
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      p.frame(can::encode(can::Foot{static_cast<std::uint8_t>(leg), true, 100}, foot_tx[leg]));
    }
  }
};

// Under faults a lock-stepped port ticks once each frame has come or been withheld; the notice
// never becomes data; a tick whose SYNC was lost keeps the node's own count; and what a bus
// brings before its next SYNC (a late or repeated copy) does not count for the new tick.
TEST(LockStepGate, AccountsForWithheldFramesWhichTheNodeNeverHears) {
  Port p;
  Tick tk;
  const auto none = [](std::uint16_t) { return false; };
  const auto joint5 = [](std::uint16_t id) { return id == can::servo_feedback_id(5); };
  tk.send(p, 1, none);  // tick 1 (not an IMU tick)
  ASSERT_TRUE(p.due());
  EXPECT_EQ(p.node.next_tick(), 1U);
  EXPECT_TRUE(p.tick());
  tk.send(p, 2, joint5);
  EXPECT_TRUE(p.due());
  EXPECT_FALSE(p.node.inputs_complete());  // joint 5 told the node nothing
  EXPECT_EQ(p.node.next_tick(), 2U);
  EXPECT_TRUE(p.tick());
  // A repeated copy of joint 3's frame after the tick, before the next SYNC: the old tick's.
  const can::Frame copy = tk.servo(3);
  p.frame(copy);
  p.frame(copy);  // and its duplicate
  EXPECT_FALSE(p.due());
  tk.send(p, 3, joint5, /*sync_lost=*/true);  // every SYNC of tick 3 lost: the node counts on
  EXPECT_TRUE(p.due());
  EXPECT_EQ(p.node.next_tick(), 3U);
  EXPECT_TRUE(p.tick());
  // A late SYNC of tick 3 after its tick has run turns nothing back, and opens no bus.
  can::E2eSender late;
  p.frame(can::encode(can::Sync{3}, late));
  EXPECT_EQ(p.node.next_tick(), 4U);
  // Until tick 4's SYNC (or its notice) the bus is not open: what comes counts for nothing.
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) p.withheld(can::servo_feedback_id(j));
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) p.withheld(can::foot_id(leg));
  for (const std::uint16_t id : {can::kIdImuAttitude, can::kIdImuRate, can::kIdImuAccel}) p.withheld(id);
  EXPECT_FALSE(p.due());
  // Joint 5 goes on missing: stale after the timeout, SAFE.
  std::uint32_t t = 4;
  for (; t < 4 + FirmwareNodeConfig{}.feedback_timeout_ticks + 1 && p.node.state() == FirmwareState::kOperational; ++t) {
    tk.send(p, t, joint5);
    ASSERT_TRUE(p.due() || t % 4 == 0) << t;  // IMU ticks wait for the IMU too
    if (t % 4 == 0) {  // the IMU's three frames, lost
      for (const std::uint16_t id : {can::kIdImuAttitude, can::kIdImuRate, can::kIdImuAccel}) p.withheld(id);
    }
    ASSERT_TRUE(p.due());
    p.tick();
  }
  EXPECT_EQ(p.node.state(), FirmwareState::kSafe);
  // Joint 5 last accepted at tick 1: SAFE on the first tick more than the timeout later.
  EXPECT_EQ(t - 1, 1U + FirmwareNodeConfig{}.feedback_timeout_ticks + 1);
}

// A SYNC the CRC refuses still opens its bus (a corrupted frame is its tick's own); heartbeat
// ticks wait for every device's heartbeat and the time master's on each bus.
TEST(LockStepGate, ACorruptedSyncOpensItsBusAndHeartbeatTicksWaitForEveryHeartbeat) {
  LockStepGate gate(2);
  can::E2eSender tx;
  can::Frame sync = can::encode(can::Sync{100}, tx);
  sync.data[3] = static_cast<std::uint8_t>(sync.data[3] ^ 0x10U);  // after its CRC
  gate.on_frame(sync, 0);
  gate.on_withheld(can::kIdSync, 1);
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) gate.on_withheld(can::servo_feedback_id(j), 0);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) gate.on_withheld(can::foot_id(leg), 1);
  for (const std::uint16_t id : {can::kIdImuAttitude, can::kIdImuRate, can::kIdImuAccel}) gate.on_withheld(id, 1);
  EXPECT_TRUE(gate.accounted(101));   // not a heartbeat tick
  EXPECT_FALSE(gate.accounted(100));  // a heartbeat tick: none has come
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) gate.on_withheld(can::heartbeat_id(can::servo_node(leg)), 0);
  gate.on_withheld(can::heartbeat_id(can::Node::kImu), 1);
  gate.on_withheld(can::heartbeat_id(can::Node::kSimulator), 0);
  EXPECT_FALSE(gate.accounted(100));  // the time master's on bus 1 still due
  gate.on_withheld(can::heartbeat_id(can::Node::kSimulator), 1);
  EXPECT_TRUE(gate.accounted(100));
  gate.close(100);
  EXPECT_FALSE(gate.accounted(101));
}

TEST(LockStepGate, RefusesABusCountOutsideOneToEight) {
  EXPECT_THROW(LockStepGate(0), std::invalid_argument);
  EXPECT_THROW(LockStepGate(9), std::invalid_argument);
}

}  // namespace
}  // namespace boogie::bus
