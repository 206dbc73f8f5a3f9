// The plant's bus nodes: what they send each tick, and the servos' command timeout and e-stop.
#include <set>

#include <gtest/gtest.h>

#include "boogie/common/can/quantize.hpp"
#include "boogie/nodes/plant_nodes.hpp"

namespace boogie::nodes {
namespace {

struct Firmware {
  std::array<can::E2eSender, robot::kNumLegs> tx{};
  void command_all(PlantNodes& n, std::uint32_t tick, double tau_Nm = 2.0, bool enable = true) {
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const auto raw = can::torque_command(tau_Nm);
      n.on_frame(can::encode(can::LegCommand{static_cast<std::uint8_t>(leg), enable, {raw, raw, raw}, static_cast<std::uint8_t>(tick & 7U)}, tx[leg]),
                 tick);
    }
  }
};

TEST(PlantNodes, EmitSyncOnEveryBusThenTheTicksReadings) {
  PlantNodes nodes(bus::Topology::default_fd());
  std::vector<BusFrame> out;
  plant::SensorReadings r;
  r.q_rad[4] = 0.25;
  nodes.emit(0, r, out);  // tick 0: with the IMU and the heartbeats
  std::set<std::size_t> sync_buses;
  std::size_t feedback = 0, feet = 0, imu = 0;
  for (const BusFrame& f : out) {
    if (f.second.id == can::kIdSync) sync_buses.insert(f.first);
    feedback += f.second.id >= can::kIdServoFeedback && f.second.id < can::kIdFoot ? 1 : 0;
    feet += f.second.id >= can::kIdFoot && f.second.id < can::kIdFoot + 6 ? 1 : 0;
    imu += f.second.id >= can::kIdImuAttitude && f.second.id <= can::kIdImuAccel ? 1 : 0;
  }
  EXPECT_EQ(sync_buses.size(), 3U);
  EXPECT_EQ(out.front().second.id, can::kIdSync);
  EXPECT_EQ(feedback, 18U);
  EXPECT_EQ(feet, 6U);
  EXPECT_EQ(imu, 3U);
  for (const BusFrame& f : out) {
    if (f.second.id == can::servo_feedback_id(4)) {
      can::ServoFeedback fb;
      ASSERT_TRUE(can::decode(f.second, fb));
      EXPECT_EQ(fb.angle, 2500);
      EXPECT_EQ(f.first, 0U);  // leg 2's servo sits on can0
    }
  }
  out.clear();
  nodes.emit(1, r, out);
  for (const BusFrame& f : out) EXPECT_FALSE(f.second.id >= can::kIdImuAttitude && f.second.id <= can::kIdImuAccel);  // 250 Hz
}

TEST(PlantNodes, ServosGoLimpWhenCommandsStopAndRecoverWhenTheyReturn) {
  PlantNodesConfig config;
  config.command_timeout_ticks = 3;
  PlantNodes nodes(bus::Topology::default_fd(), config);
  Firmware fw;
  std::uint32_t t = 0;
  for (; t < 10; ++t) {
    fw.command_all(nodes, t);
    ASSERT_TRUE(nodes.commands_complete(t));
    EXPECT_DOUBLE_EQ(nodes.torques(t)[0], 2.0);
  }
  // Commands cut after tick 9: the last command is applied for 3 more ticks, then zero.
  std::uint32_t zero_at = 0;
  for (; t < 20 && zero_at == 0; ++t) {
    EXPECT_FALSE(nodes.commands_complete(t));
    if (nodes.torques(t)[0] == 0.0) zero_at = t;
  }
  EXPECT_EQ(zero_at, 9U + config.command_timeout_ticks + 1);
  std::printf("[figure] commands cut after tick 9: servos at zero torque from tick %u (timeout %u ticks)\n", zero_at,
              config.command_timeout_ticks);
  fw.command_all(nodes, t);
  EXPECT_DOUBLE_EQ(nodes.torques(t)[0], 2.0);  // restored at once
  EXPECT_GT(nodes.counters().timeout_ticks, 0U);
}

TEST(PlantNodes, DisabledCommandsCorruptFramesAndEStop) {
  PlantNodes nodes(bus::Topology::default_fd());
  Firmware fw;
  fw.command_all(nodes, 0, 3.0, false);
  EXPECT_DOUBLE_EQ(nodes.torques(0)[5], 0.0);  // the enable bit clear: zero torque
  can::E2eSender tx;
  can::Frame bad = can::encode(can::LegCommand{0, true, {5000, 5000, 5000}}, tx);
  bad.data[2] ^= 0x80;
  nodes.on_frame(bad, 1);
  EXPECT_EQ(nodes.counters().rejected, 1U);
  fw.command_all(nodes, 2, 3.0);
  EXPECT_DOUBLE_EQ(nodes.torques(2)[0], 3.0);
  can::E2eSender host;
  nodes.on_frame(can::encode(can::EStop{can::Node::kHost, 0}, host), 3);
  fw.command_all(nodes, 3, 3.0);
  EXPECT_DOUBLE_EQ(nodes.torques(3)[0], 0.0);  // e-stop: within the tick
  EXPECT_TRUE(nodes.estopped());
}

// Lock-step under faults: a leg's command counts for the tick when it came (usable or not) or
// was withheld; a late copy naming an earlier tick does not. A stopped servo node applies no
// torque and hears nothing; restarted, it starts afresh (E2E counters from 0, no command yet).
TEST(PlantNodes, AccountForWithheldCommandsAndRestartAStoppedServoNode) {
  PlantNodesConfig config;
  config.servo_stop.push_back({2, 0.005, 0.003});  // leg 2 off for ticks 5-7 at 1 kHz
  PlantNodes nodes(bus::Topology::default_fd(), config);
  Firmware fw;
  std::vector<BusFrame> out;
  const plant::SensorReadings r{};
  const auto counter_of = [&](std::uint16_t id) {
    for (const BusFrame& f : out) {
      if (f.second.id == id) return static_cast<int>(can::e2e_counter(f.second));
    }
    return -1;
  };
  const std::uint16_t joint6 = can::servo_feedback_id(6);  // leg 2's first joint
  for (std::uint32_t t = 1; t < 10; ++t) {  // tick 0 also waits for the firmware's heartbeats
    out.clear();
    nodes.emit(t, r, out);
    if (t == 8) {
      EXPECT_EQ(counter_of(joint6), 0) << "a restarted node counts from 0";
    }
    if (t == 4) {  // leg 0's command withheld, a stale copy of tick 3's for leg 1
      can::E2eSender old;
      nodes.on_frame(can::encode(can::LegCommand{1, true, {2000, 2000, 2000}, 3}, old), t);
      for (std::size_t leg = 2; leg < robot::kNumLegs; ++leg) {
        nodes.on_frame(can::encode(can::LegCommand{static_cast<std::uint8_t>(leg), true, {2000, 2000, 2000}, 4}, fw.tx[leg]), t);
      }
      nodes.on_withheld(can::leg_command_id(0), 0);
      EXPECT_FALSE(nodes.commands_accounted(t)) << "leg 1's copy names tick 3";
      nodes.on_withheld(can::leg_command_id(1), 0);
      EXPECT_TRUE(nodes.commands_accounted(t));
      EXPECT_FALSE(nodes.commands_complete(t));
    } else {
      fw.command_all(nodes, t);
      EXPECT_TRUE(nodes.commands_accounted(t));
    }
    const plant::JointArray tau = nodes.torques(t);
    const bool off = t >= 5 && t < 8;  // back on at 8, the first valid command applies at once
    EXPECT_EQ(tau[6], off ? 0.0 : 2.0) << t;
  }
  EXPECT_EQ(nodes.counters().restarts, 1U);
  EXPECT_EQ(nodes.counters().off_ticks, 3U);
}

}  // namespace
}  // namespace boogie::nodes
