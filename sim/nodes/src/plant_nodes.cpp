#include "boogie/nodes/plant_nodes.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "boogie/common/can/quantize.hpp"

namespace boogie::nodes {

namespace {

/// Whether message `id` is due at `tick` by the protocol's period.
bool due(std::uint16_t id, std::uint32_t tick) { return tick % can::find_message(id)->period_ticks == 0; }

}  // namespace

PlantNodes::PlantNodes(const bus::Topology& topology, const PlantNodesConfig& config)
    : buses_(topology.buses.size()), rate_hz_(topology.rate_hz), config_(config) {
  bus::validate(topology);
  bus_of_id_ = bus::bus_by_id(topology);
}

std::size_t PlantNodes::bus_of(std::uint16_t id) const { return bus_of_id_.at(id); }

void PlantNodes::power(std::uint32_t tick) {
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    Leg& l = legs_[leg];
    const bool off = bus::any_covers(config_.servo_stop, leg, static_cast<double>(tick) / rate_hz_);
    if (l.off && !off) {  // back on: a node at power-up
      const can::E2eCounters kept = l.rx.counters();
      l = Leg{};
      restarted_e2e_ += kept;
      for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) tx(can::servo_feedback_id(leg * robot::kJointsPerLeg + j)) = {};
      tx(can::heartbeat_id(can::servo_node(leg))) = {};
      ++counters_.restarts;
    }
    l.off = off;
    if (off) ++counters_.off_ticks;
  }
}

void PlantNodes::emit(std::uint32_t tick, const plant::SensorReadings& r, std::vector<BusFrame>& out) {
  if (!config_.servo_stop.empty()) power(tick);
  const auto send = [&](can::Frame f) { out.emplace_back(bus_of(f.id), f); };
  // SYNC on every bus (one alive counter per bus would be the real master's; the frame is the same).
  const can::Frame sync = can::encode(can::Sync{tick}, tx(can::kIdSync));
  for (std::size_t b = 0; b < buses_; ++b) out.emplace_back(b, sync);
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    const std::size_t leg = j / robot::kJointsPerLeg;
    can::ServoFeedback fb;
    fb.joint = static_cast<std::uint8_t>(j);
    const bool timed_out = timed_out_at(legs_[leg], tick);
    fb.status = static_cast<std::uint8_t>((applies(legs_[leg], tick) ? can::kServoEnabled : 0) | (timed_out && legs_[leg].valid ? can::kServoTimedOut : 0));
    fb.angle = can::quantize<std::int16_t>(r.q_rad[j], can::kAngleLsb_rad);
    fb.velocity = can::quantize<std::int16_t>(r.qd_rad_s[j], can::kRateLsb_rad_s);
    fb.torque = can::quantize<std::int16_t>(r.tau_Nm[j], can::kTorqueLsb_Nm);
    send(can::encode(fb, tx(can::servo_feedback_id(j))));
  }
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const can::Foot f{static_cast<std::uint8_t>(leg), r.foot_contact[leg], can::quantize<std::uint16_t>(r.foot_force_N[leg], can::kForceLsb_N)};
    send(can::encode(f, tx(can::foot_id(leg))));
  }
  if (due(can::kIdImuAttitude, tick)) {
    can::ImuTriple att, rate, acc;
    for (int k = 0; k < 3; ++k) {
      att.v[static_cast<std::size_t>(k)] = can::quantize<std::int16_t>(r.rpy_rad[k], can::kAngleLsb_rad);
      rate.v[static_cast<std::size_t>(k)] = can::quantize<std::int16_t>(r.angular_rate_rad_s[k], can::kRateLsb_rad_s);
      acc.v[static_cast<std::size_t>(k)] = can::quantize<std::int16_t>(r.specific_force_mps2[k], can::kAccelLsb_mps2);
    }
    send(can::encode(can::kIdImuAttitude, att, tx(can::kIdImuAttitude)));
    send(can::encode(can::kIdImuRate, rate, tx(can::kIdImuRate)));
    send(can::encode(can::kIdImuAccel, acc, tx(can::kIdImuAccel)));
  }
  if (due(can::heartbeat_id(can::Node::kSimulator), tick)) {
    const can::NodeState st = estopped_ ? can::NodeState::kEStopped : can::NodeState::kOperational;
    for (can::Node n : can::kHeartbeatNodes) {
      if (n == can::Node::kFirmware || n == can::Node::kHost) continue;  // not the plant's nodes
      const can::Frame f = can::encode(can::Heartbeat{n, st, 0}, tx(can::heartbeat_id(n)));
      if (n == can::Node::kSimulator) {
        for (std::size_t b = 0; b < buses_; ++b) out.emplace_back(b, f);
      } else {
        send(f);
      }
    }
  }
}

void PlantNodes::on_frame(const can::Frame& f, std::uint32_t tick, std::size_t bus) {
  ++counters_.frames;
  if (f.id == can::heartbeat_id(can::Node::kFirmware) || f.id == can::heartbeat_id(can::Node::kHost)) {
    can::E2eReceiver& rx = f.id == can::heartbeat_id(can::Node::kHost) ? host_heartbeat_rx_ : firmware_heartbeat_rx_[std::min<std::size_t>(bus, 7)];
    const can::E2eStatus st = rx.check(f, can::protection_id(f.id), tick);
    if (st != can::E2eStatus::kOk && st != can::E2eStatus::kFirst) ++counters_.rejected;
    if (f.id == can::heartbeat_id(can::Node::kFirmware)) firmware_heartbeats_seen_ |= 1U << std::min<std::size_t>(bus, 31);
    return;
  }
  if (f.id == can::kIdEStop) {
    if (estop_rx_.check(f, can::protection_id(f.id), tick) == can::E2eStatus::kCrcError) {
      ++counters_.rejected;
      return;
    }
    estopped_ = true;
    return;
  }
  if (f.id >= can::kIdLegCommand && f.id < can::leg_command_id(robot::kNumLegs)) {
    Leg& l = legs_[f.id - can::kIdLegCommand];
    if (l.off) return;  // a node without power hears nothing
    const can::E2eStatus st = l.rx.check(f, can::protection_id(f.id), tick);
    can::LegCommand c;
    const bool readable = can::decode(f, c);
    // This tick's command, usable or not: unreadable (corrupted: no copy of it comes late), or
    // naming this tick (a late or repeated copy names an earlier one).
    if (st == can::E2eStatus::kCrcError || (readable && c.tick_mod8 == (tick & 7U))) l.accounted = true;
    if ((st != can::E2eStatus::kOk && st != can::E2eStatus::kFirst) || !readable) {
      ++counters_.rejected;
      return;
    }
    l.command = c;
    for (std::int16_t t : c.tau) counters_.max_abs_command_counts = std::max(counters_.max_abs_command_counts, std::abs(std::int32_t{t}));
    l.valid = true;
    l.fresh = true;
    l.tick = tick;
    l.answered_mod8 = c.tick_mod8;
    return;
  }
  const can::MessageSpec* m = can::find_message(f.id);
  const bool heard = m != nullptr && (m->kind == can::Kind::kHeartbeat || m->kind == can::Kind::kHostMode ||
                                      m->kind == can::Kind::kHostMotion || m->kind == can::Kind::kSync);
  if (!heard) ++counters_.unexpected;  // the plant's own frames come back on no bus; others are not for it
}

void PlantNodes::on_withheld(std::uint16_t id, std::size_t bus) {
  if (id >= can::kIdLegCommand && id < can::leg_command_id(robot::kNumLegs)) legs_[id - can::kIdLegCommand].accounted = true;
  if (id == can::heartbeat_id(can::Node::kFirmware)) firmware_heartbeats_seen_ |= 1U << std::min<std::size_t>(bus, 31);
}

bool PlantNodes::commands_accounted(std::uint32_t tick) const {
  for (const Leg& l : legs_) {
    if (!l.off && !l.accounted && (!l.fresh || l.answered_mod8 != (tick & 7U))) return false;
  }
  return !due(can::heartbeat_id(can::Node::kFirmware), tick) || firmware_heartbeats_seen_ == (1U << buses_) - 1U;
}

bool PlantNodes::commands_complete(std::uint32_t tick) const {
  for (const Leg& l : legs_) {
    if (!l.fresh || l.answered_mod8 != (tick & 7U)) return false;
  }
  return true;
}

plant::JointArray PlantNodes::torques(std::uint32_t tick) {
  plant::JointArray tau{};
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    Leg& l = legs_[leg];
    if (timed_out_at(l, tick)) ++counters_.timeout_ticks;
    if (applies(l, tick)) {
      for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) tau[leg * robot::kJointsPerLeg + j] = can::dequantize(l.command.tau[j], can::kTorqueLsb_Nm);
    }
    l.fresh = false;
    l.accounted = false;
  }
  firmware_heartbeats_seen_ = 0;
  return tau;
}

const PlantNodesCounters& PlantNodes::counters() {
  counters_.command_e2e = restarted_e2e_;
  for (const Leg& l : legs_) counters_.command_e2e += l.rx.counters();
  counters_.e2e = counters_.command_e2e;
  counters_.e2e += estop_rx_.counters();
  counters_.e2e += host_heartbeat_rx_.counters();
  for (const can::E2eReceiver& r : firmware_heartbeat_rx_) counters_.e2e += r.counters();
  return counters_;
}

}  // namespace boogie::nodes
