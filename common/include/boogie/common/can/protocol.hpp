// Boogie's CAN protocol: ids, nodes, payloads and their codec. The firmware and the simulator
// share this file and nothing else at run time; common/can/boogie.dbc describes the same frames
// for other tools (checked both ways by tests/unit/common/can_dbc_test.cpp).
//
// Every frame is at most 8 bytes, so it fits classic CAN and CAN FD alike, and every one carries
// the E2E header (e2e.hpp) in bytes 0-1. Multi-byte fields are little-endian, in fixed LSBs:
// the codec works on integers, and quantize.hpp turns physical values into them.
//
// Ids follow urgency (lower wins arbitration): e-stop 0x001, sync 0x010, commands 0x1xx,
// feedback 0x2xx, telemetry (heartbeats) 0x7xx.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "boogie/common/can/e2e.hpp"
#include "boogie/common/can/frame.hpp"
#include "boogie/common/robot.hpp"

namespace boogie::can {

inline constexpr std::uint8_t kProtocolVersion = 1;

// ---- nodes ---------------------------------------------------------------------------------

enum class Node : std::uint8_t {
  kFirmware = 0x01,
  kSimulator = 0x02,  ///< the plant side, and the time master
  kHost = 0x03,
  kServoLeg1 = 0x10,  ///< + leg index: the three servos of a leg share one node (a leg board)
  kFootLeg1 = 0x18,   ///< + leg index: the leg's foot force sensor
  kImu = 0x20,
};

constexpr Node servo_node(std::size_t leg) { return static_cast<Node>(0x10 + leg); }
constexpr Node foot_node(std::size_t leg) { return static_cast<Node>(0x18 + leg); }
/// The leg whose servo node `n` is; robot::kNumLegs for any other node.
constexpr std::size_t servo_leg(Node n) {
  const auto v = static_cast<unsigned>(n);
  const auto first = static_cast<unsigned>(servo_node(0));
  return v >= first && v < first + robot::kNumLegs ? v - first : robot::kNumLegs;
}

/// The default harness (bus::Topology::default_fd, and the MCU application's): three buses,
/// legs 2b and 2b + 1 on bus b.
inline constexpr std::size_t kDefaultBuses = 3;
constexpr std::size_t default_bus_of_leg(std::size_t leg) { return leg / (robot::kNumLegs / kDefaultBuses); }

/// What a node reports in its heartbeat.
enum class NodeState : std::uint8_t { kInit = 0, kOperational = 1, kSafe = 2, kEStopped = 3 };

// ---- ids -------------------------------------------------------------------------------------

inline constexpr std::uint16_t kIdEStop = 0x001;
inline constexpr std::uint16_t kIdSync = 0x010;
inline constexpr std::uint16_t kIdLegCommand = 0x100;     ///< + leg (0..5)
inline constexpr std::uint16_t kIdHostMode = 0x180;
inline constexpr std::uint16_t kIdHostMotion = 0x181;
inline constexpr std::uint16_t kIdServoFeedback = 0x200;  ///< + joint (0..17)
inline constexpr std::uint16_t kIdFoot = 0x220;           ///< + leg (0..5)
inline constexpr std::uint16_t kIdImuAttitude = 0x230;
inline constexpr std::uint16_t kIdImuRate = 0x231;
inline constexpr std::uint16_t kIdImuAccel = 0x232;
inline constexpr std::uint16_t kIdHeartbeat = 0x700;      ///< + node id

constexpr std::uint16_t leg_command_id(std::size_t leg) { return static_cast<std::uint16_t>(kIdLegCommand + leg); }
constexpr std::uint16_t servo_feedback_id(std::size_t joint) { return static_cast<std::uint16_t>(kIdServoFeedback + joint); }
constexpr std::uint16_t foot_id(std::size_t leg) { return static_cast<std::uint16_t>(kIdFoot + leg); }
constexpr std::uint16_t heartbeat_id(Node n) { return static_cast<std::uint16_t>(kIdHeartbeat + static_cast<unsigned>(n)); }

// ---- LSBs (physical value of one count) ------------------------------------------------------

inline constexpr double kTorqueLsb_Nm = 0.001;        ///< int16: ±32.767 N·m, commands clamp to ±10
inline constexpr double kAngleLsb_rad = 1e-4;         ///< int16: ±3.2767 rad
inline constexpr double kRateLsb_rad_s = 1e-3;        ///< int16: ±32.767 rad/s
inline constexpr double kForceLsb_N = 0.01;           ///< uint16: 0..655.35 N
inline constexpr double kAccelLsb_mps2 = 0.01;        ///< int16: ±327.67 m/s²
inline constexpr double kSpeedLsb_mps = 1e-3;         ///< int16: ±32.767 m/s (host motion commands)

// ---- payloads (integers, in the LSBs above) --------------------------------------------------

struct EStop {
  Node source = Node::kHost;
  std::uint8_t reason = 0;  ///< 0 operator, 1 firmware fault, 2 simulator
};

struct Sync {
  std::uint32_t tick = 0;  ///< control tick the master starts now
};

struct LegCommand {
  std::uint8_t leg = 0;
  bool enable = false;                  ///< false: the servos apply zero torque
  std::array<std::int16_t, 3> tau{};    ///< hip, knee, ankle [kTorqueLsb_Nm]
  std::uint8_t tick_mod8 = 0;           ///< the control tick (mod 8) whose feedback this answers
};

/// The mode a host asks for (the firmware's state machine: core/motion.hpp). Values past
/// kSafe are not modes: the firmware rejects and counts them.
enum class HostModeKind : std::uint8_t { kIdle = 0, kStand = 1, kWalk = 2, kSit = 3, kSafe = 4 };
inline constexpr std::uint8_t kHostModeCount = 5;

/// The host's mode and gait: sent every period (so that a restarted firmware learns them), and at
/// once on a change.
struct HostMode {
  HostModeKind mode = HostModeKind::kIdle;  ///< decoded as sent: may hold a value >= kHostModeCount
  std::uint8_t gait = 0;                    ///< core::Gait
};

/// The host's motion command in the body frame, every period while it commands (its silence is
/// the firmware's host timeout).
struct HostMotion {
  std::int16_t vx = 0;  ///< forward speed [kSpeedLsb_mps]
  std::int16_t vy = 0;  ///< lateral speed [kSpeedLsb_mps]
  std::int16_t wz = 0;  ///< yaw rate [kRateLsb_rad_s]
};

/// Status nibble of servo feedback.
inline constexpr std::uint8_t kServoEnabled = 0x1;   ///< applying the commanded torque
inline constexpr std::uint8_t kServoTimedOut = 0x2;  ///< no valid command within the timeout: zero torque

struct ServoFeedback {
  std::uint8_t joint = 0;  ///< 0..17
  std::uint8_t status = 0;
  std::int16_t angle = 0;     ///< [kAngleLsb_rad]
  std::int16_t velocity = 0;  ///< [kRateLsb_rad_s]
  std::int16_t torque = 0;    ///< measured [kTorqueLsb_Nm]
};

struct Foot {
  std::uint8_t leg = 0;
  bool contact = false;
  std::uint16_t force = 0;  ///< normal force [kForceLsb_N]
};

struct ImuTriple {
  std::array<std::int16_t, 3> v{};  ///< attitude roll/pitch/yaw [kAngleLsb_rad], rate [kRateLsb_rad_s], accel [kAccelLsb_mps2]
};

struct Heartbeat {
  Node node = Node::kFirmware;
  NodeState state = NodeState::kInit;
  std::uint8_t flags = 0;
};

// ---- the message table -----------------------------------------------------------------------

enum class Kind : std::uint8_t { kEStop, kSync, kLegCommand, kHostMode, kHostMotion, kServoFeedback, kFoot, kImuAttitude, kImuRate, kImuAccel, kHeartbeat };

struct MessageSpec {
  Kind kind;
  std::uint16_t id;
  std::uint8_t len;
  /// Period in control ticks; for event messages the shortest interval the senders keep (the
  /// worst case the bus-load budget assumes).
  std::uint16_t period_ticks;
  bool periodic;
  Node sender;
};

/// Nodes that send a heartbeat (the foot sensors are reported by their readings alone).
inline constexpr std::array<Node, 10> kHeartbeatNodes{Node::kFirmware, Node::kSimulator, Node::kHost, servo_node(0),
                                                      servo_node(1), servo_node(2), servo_node(3), servo_node(4),
                                                      servo_node(5), Node::kImu};
inline constexpr std::size_t kMessageCount =
    1 + 1 + robot::kNumLegs + 2 + robot::kNumJoints + robot::kNumLegs + 3 + kHeartbeatNodes.size();

/// Every frame of the protocol, one entry per CAN id, in id order.
constexpr std::array<MessageSpec, kMessageCount> message_table() {
  std::array<MessageSpec, kMessageCount> t{};
  std::size_t i = 0;
  t[i++] = {Kind::kEStop, kIdEStop, 4, 10, false, Node::kHost};
  t[i++] = {Kind::kSync, kIdSync, 6, 1, true, Node::kSimulator};
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) t[i++] = {Kind::kLegCommand, leg_command_id(leg), 8, 1, true, Node::kFirmware};
  t[i++] = {Kind::kHostMode, kIdHostMode, 3, 100, true, Node::kHost};
  t[i++] = {Kind::kHostMotion, kIdHostMotion, 8, 10, true, Node::kHost};
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    t[i++] = {Kind::kServoFeedback, servo_feedback_id(j), 8, 1, true, servo_node(j / robot::kJointsPerLeg)};
  }
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) t[i++] = {Kind::kFoot, foot_id(leg), 4, 1, true, foot_node(leg)};
  t[i++] = {Kind::kImuAttitude, kIdImuAttitude, 8, 4, true, Node::kImu};
  t[i++] = {Kind::kImuRate, kIdImuRate, 8, 4, true, Node::kImu};
  t[i++] = {Kind::kImuAccel, kIdImuAccel, 8, 4, true, Node::kImu};
  for (Node n : kHeartbeatNodes) t[i++] = {Kind::kHeartbeat, heartbeat_id(n), 4, 100, true, n};
  return t;
}

inline constexpr std::array<MessageSpec, kMessageCount> kMessages = message_table();

namespace detail {

inline constexpr std::uint8_t kNoMessage = 0xFF;

/// Index into kMessages of every 11-bit id (kNoMessage for ids the protocol does not use), so
/// that a receiver finds a frame's entry without a search.
constexpr std::array<std::uint8_t, kMaxStandardId + 1> index_of_id() {
  std::array<std::uint8_t, kMaxStandardId + 1> t{};
  t.fill(kNoMessage);
  for (std::size_t i = 0; i < kMessages.size(); ++i) t[kMessages[i].id] = static_cast<std::uint8_t>(i);
  return t;
}

inline constexpr std::array<std::uint8_t, kMaxStandardId + 1> kIndexOfId = index_of_id();

}  // namespace detail

/// The table entry of a CAN id, or nullptr for an id the protocol does not use.
constexpr const MessageSpec* find_message(std::uint16_t id) {
  if (id > kMaxStandardId || detail::kIndexOfId[id] == detail::kNoMessage) return nullptr;
  return &kMessages[detail::kIndexOfId[id]];
}

/// Position of a CAN id in kMessages (for per-message state); only for ids find_message knows.
constexpr std::size_t message_index(std::uint16_t id) { return detail::kIndexOfId[id & kMaxStandardId]; }

// ---- codec -----------------------------------------------------------------------------------

namespace detail {

constexpr void put_u16(Frame& f, std::size_t at, std::uint16_t v) {
  f.data[at] = static_cast<std::uint8_t>(v & 0xFFU);
  f.data[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
constexpr void put_i16(Frame& f, std::size_t at, std::int16_t v) { put_u16(f, at, static_cast<std::uint16_t>(v)); }
constexpr void put_u32(Frame& f, std::size_t at, std::uint32_t v) {
  put_u16(f, at, static_cast<std::uint16_t>(v & 0xFFFFU));
  put_u16(f, at + 2, static_cast<std::uint16_t>(v >> 16));
}
constexpr std::uint16_t get_u16(const Frame& f, std::size_t at) {
  return static_cast<std::uint16_t>(f.data[at] | (f.data[at + 1] << 8));
}
constexpr std::int16_t get_i16(const Frame& f, std::size_t at) { return static_cast<std::int16_t>(get_u16(f, at)); }
constexpr std::uint32_t get_u32(const Frame& f, std::size_t at) {
  return static_cast<std::uint32_t>(get_u16(f, at)) | (static_cast<std::uint32_t>(get_u16(f, at + 2)) << 16);
}

constexpr Frame start(std::uint16_t id) {
  Frame f;
  f.id = id;
  const MessageSpec* m = find_message(id);
  f.len = m != nullptr ? m->len : 0;
  return f;
}

/// The frame has the id's length (what a receiver checks before decoding).
constexpr bool shaped(const Frame& f, std::uint16_t id) {
  const MessageSpec* m = find_message(id);
  return m != nullptr && f.id == id && f.len == m->len;
}

}  // namespace detail

/// Protection id of a frame: see data_id().
constexpr std::uint16_t protection_id(std::uint16_t can_id) { return data_id(can_id, kProtocolVersion); }

/// Encoders fill the payload and the E2E header (advancing `e2e`).
constexpr Frame encode(const EStop& m, E2eSender& e2e) {
  Frame f = detail::start(kIdEStop);
  f.data[2] = m.reason;
  f.data[3] = static_cast<std::uint8_t>(m.source);
  e2e.protect(f, protection_id(f.id));
  return f;
}

constexpr Frame encode(const Sync& m, E2eSender& e2e) {
  Frame f = detail::start(kIdSync);
  detail::put_u32(f, 2, m.tick);
  e2e.protect(f, protection_id(f.id));
  return f;
}

/// Encodes into `f` in place, writing its id, length and the message's bytes only: for a frame
/// whose bytes past the payload are already zero (a default Frame, or one this wrote before), as
/// the firmware's six command frames every tick. Spares clearing and copying 64 bytes.
constexpr void encode_into(Frame& f, const LegCommand& m, E2eSender& e2e) {
  f.id = leg_command_id(m.leg);
  const MessageSpec* spec = find_message(f.id);
  f.len = spec != nullptr ? spec->len : 0;
  for (std::size_t j = 0; j < 3; ++j) detail::put_i16(f, 2 + 2 * j, m.tau[j]);
  e2e.protect(f, protection_id(f.id), static_cast<std::uint8_t>((m.enable ? 1U : 0U) | ((m.tick_mod8 & 7U) << 1)));
}

constexpr Frame encode(const LegCommand& m, E2eSender& e2e) {
  Frame f = detail::start(leg_command_id(m.leg));
  encode_into(f, m, e2e);
  return f;
}

constexpr Frame encode(const HostMode& m, E2eSender& e2e) {
  Frame f = detail::start(kIdHostMode);
  f.data[2] = m.gait;
  e2e.protect(f, protection_id(f.id), static_cast<std::uint8_t>(m.mode));  // the nibble: protect() keeps its low 4 bits
  return f;
}

constexpr Frame encode(const HostMotion& m, E2eSender& e2e) {
  Frame f = detail::start(kIdHostMotion);
  detail::put_i16(f, 2, m.vx);
  detail::put_i16(f, 4, m.vy);
  detail::put_i16(f, 6, m.wz);
  e2e.protect(f, protection_id(f.id));
  return f;
}

constexpr Frame encode(const ServoFeedback& m, E2eSender& e2e) {
  Frame f = detail::start(servo_feedback_id(m.joint));
  detail::put_i16(f, 2, m.angle);
  detail::put_i16(f, 4, m.velocity);
  detail::put_i16(f, 6, m.torque);
  e2e.protect(f, protection_id(f.id), m.status);
  return f;
}

constexpr Frame encode(const Foot& m, E2eSender& e2e) {
  Frame f = detail::start(foot_id(m.leg));
  detail::put_u16(f, 2, m.force);
  e2e.protect(f, protection_id(f.id), m.contact ? 1 : 0);
  return f;
}

/// `id` is one of kIdImuAttitude, kIdImuRate, kIdImuAccel.
constexpr Frame encode(std::uint16_t id, const ImuTriple& m, E2eSender& e2e) {
  Frame f = detail::start(id);
  for (std::size_t k = 0; k < 3; ++k) detail::put_i16(f, 2 + 2 * k, m.v[k]);
  e2e.protect(f, protection_id(f.id));
  return f;
}

constexpr Frame encode(const Heartbeat& m, E2eSender& e2e) {
  Frame f = detail::start(heartbeat_id(m.node));
  f.data[2] = static_cast<std::uint8_t>(m.node);
  f.data[3] = m.flags;
  e2e.protect(f, protection_id(f.id), static_cast<std::uint8_t>(m.state));
  return f;
}

/// Decoders check the id and the length only (the E2E check is the receiver's, E2eReceiver) and
/// return false for a frame that is not that message.
constexpr bool decode(const Frame& f, EStop& m) {
  if (!detail::shaped(f, kIdEStop)) return false;
  m.reason = f.data[2];
  m.source = static_cast<Node>(f.data[3]);
  return true;
}

constexpr bool decode(const Frame& f, Sync& m) {
  if (!detail::shaped(f, kIdSync)) return false;
  m.tick = detail::get_u32(f, 2);
  return true;
}

constexpr bool decode(const Frame& f, LegCommand& m) {
  if (f.id < kIdLegCommand || f.id >= leg_command_id(robot::kNumLegs) || !detail::shaped(f, f.id)) return false;
  m.leg = static_cast<std::uint8_t>(f.id - kIdLegCommand);
  m.enable = (e2e_nibble(f) & 1U) != 0;
  m.tick_mod8 = static_cast<std::uint8_t>(e2e_nibble(f) >> 1);
  for (std::size_t j = 0; j < 3; ++j) m.tau[j] = detail::get_i16(f, 2 + 2 * j);
  return true;
}

constexpr bool decode(const Frame& f, HostMode& m) {
  if (!detail::shaped(f, kIdHostMode)) return false;
  m.mode = static_cast<HostModeKind>(e2e_nibble(f));
  m.gait = f.data[2];
  return true;
}

constexpr bool decode(const Frame& f, HostMotion& m) {
  if (!detail::shaped(f, kIdHostMotion)) return false;
  m.vx = detail::get_i16(f, 2);
  m.vy = detail::get_i16(f, 4);
  m.wz = detail::get_i16(f, 6);
  return true;
}

constexpr bool decode(const Frame& f, ServoFeedback& m) {
  if (f.id < kIdServoFeedback || f.id >= servo_feedback_id(robot::kNumJoints) || !detail::shaped(f, f.id)) return false;
  m.joint = static_cast<std::uint8_t>(f.id - kIdServoFeedback);
  m.status = e2e_nibble(f);
  m.angle = detail::get_i16(f, 2);
  m.velocity = detail::get_i16(f, 4);
  m.torque = detail::get_i16(f, 6);
  return true;
}

constexpr bool decode(const Frame& f, Foot& m) {
  if (f.id < kIdFoot || f.id >= foot_id(robot::kNumLegs) || !detail::shaped(f, f.id)) return false;
  m.leg = static_cast<std::uint8_t>(f.id - kIdFoot);
  m.contact = (e2e_nibble(f) & 1U) != 0;
  m.force = detail::get_u16(f, 2);
  return true;
}

constexpr bool decode(const Frame& f, ImuTriple& m) {
  if (f.id < kIdImuAttitude || f.id > kIdImuAccel || !detail::shaped(f, f.id)) return false;
  for (std::size_t k = 0; k < 3; ++k) m.v[k] = detail::get_i16(f, 2 + 2 * k);
  return true;
}

constexpr bool decode(const Frame& f, Heartbeat& m) {
  if (f.id < kIdHeartbeat || !detail::shaped(f, f.id)) return false;
  m.node = static_cast<Node>(f.data[2]);
  m.state = static_cast<NodeState>(e2e_nibble(f));
  m.flags = f.data[3];
  return true;
}

}  // namespace boogie::can
