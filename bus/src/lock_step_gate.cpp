#include "boogie/bus/lock_step_gate.hpp"

#include <array>
#include <stdexcept>

#include "boogie/common/can/e2e.hpp"
#include "boogie/common/can/protocol.hpp"

namespace boogie::bus {

namespace {

constexpr std::size_t kMaxBuses = 8;
constexpr std::uint32_t kAllJoints = (1U << robot::kNumJoints) - 1U;
constexpr std::uint32_t kAllFeet = (1U << robot::kNumLegs) - 1U;
constexpr std::uint32_t kDeviceHeartbeats = 0x7FU;  // the six servo nodes and the IMU
constexpr std::uint16_t kImuPeriodTicks = can::find_message(can::kIdImuAttitude)->period_ticks;
constexpr std::uint16_t kHeartbeatPeriodTicks = can::find_message(can::heartbeat_id(can::Node::kFirmware))->period_ticks;

/// Per heartbeat id (less kIdHeartbeat): its bit in seen_heartbeats_ (servo nodes 0-5, the IMU
/// 6), the time master's (8 + its bus), or none (the firmware's own, the host's).
constexpr std::uint8_t kNotAccounted = 0xFF;
constexpr std::uint8_t kMasterHeartbeat = 0xFE;
constexpr std::array<std::uint8_t, 64> kHeartbeatSeenBit = [] {
  std::array<std::uint8_t, 64> t{};
  t.fill(kNotAccounted);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) t[can::heartbeat_id(can::servo_node(leg)) - can::kIdHeartbeat] = static_cast<std::uint8_t>(leg);
  t[can::heartbeat_id(can::Node::kImu) - can::kIdHeartbeat] = 6;
  t[can::heartbeat_id(can::Node::kSimulator) - can::kIdHeartbeat] = kMasterHeartbeat;
  return t;
}();

}  // namespace

LockStepGate::LockStepGate(std::size_t buses) : buses_(buses) {
  if (buses == 0 || buses > kMaxBuses) throw std::invalid_argument("lock-step gate: 1 to 8 buses");
}

void LockStepGate::on_frame(const can::Frame& f, std::size_t bus) {
  if (f.id != can::kIdSync) {
    account(f.id, bus);
    return;
  }
  // What comes on this bus from here is the new tick's: after its SYNC, or after a SYNC the CRC
  // refused (a corrupted frame is its tick's own); not after a late copy of an old tick's.
  can::Sync s;
  const bool readable = can::decode(f, s);
  const bool newer = !ticked_ || s.tick > last_tick_;
  if (!can::e2e_intact(f, can::protection_id(f.id)) || (readable && newer)) open_buses_ |= 1U << bus;
}

void LockStepGate::on_withheld(std::uint16_t id, std::size_t bus) {
  if (id == can::kIdSync) open_buses_ |= 1U << bus;
  account(id, bus);
}

void LockStepGate::account(std::uint16_t id, std::size_t bus) {
  if (bus >= buses_ || (open_buses_ & (1U << bus)) == 0) return;
  const can::MessageSpec* m = can::find_message(id);
  if (m == nullptr) return;
  switch (m->kind) {
    case can::Kind::kServoFeedback: seen_joints_ |= 1U << (id - can::kIdServoFeedback); return;
    case can::Kind::kFoot: seen_feet_ |= 1U << (id - can::kIdFoot); return;
    case can::Kind::kImuAttitude:
    case can::Kind::kImuRate:
    case can::Kind::kImuAccel: seen_imu_ |= 1U << (id - can::kIdImuAttitude); return;
    case can::Kind::kHeartbeat: {
      const std::uint8_t bit = kHeartbeatSeenBit[static_cast<std::size_t>(id - can::kIdHeartbeat) % kHeartbeatSeenBit.size()];
      if (bit == kMasterHeartbeat) {
        seen_heartbeats_ |= 1U << (8 + bus);
      } else if (bit != kNotAccounted) {
        seen_heartbeats_ |= 1U << bit;
      }
      return;
    }
    default: return;
  }
}

bool LockStepGate::accounted(std::uint32_t tick) const {
  if (seen_joints_ != kAllJoints || seen_feet_ != kAllFeet) return false;
  if (tick % kImuPeriodTicks == 0 && seen_imu_ != 7U) return false;
  const std::uint32_t all_heartbeats = kDeviceHeartbeats | (((1U << buses_) - 1U) << 8);
  return tick % kHeartbeatPeriodTicks != 0 || seen_heartbeats_ == all_heartbeats;
}

void LockStepGate::close(std::uint32_t tick) {
  open_buses_ = 0;
  seen_joints_ = seen_feet_ = seen_imu_ = seen_heartbeats_ = 0;
  ticked_ = true;
  last_tick_ = tick;
}

}  // namespace boogie::bus
