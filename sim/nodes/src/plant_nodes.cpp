#include "boogie/nodes/plant_nodes.hpp"

#include <stdexcept>

#include "boogie/common/can/quantize.hpp"

namespace boogie::nodes {

namespace {

std::size_t table_index(std::uint16_t id) {
  for (std::size_t i = 0; i < can::kMessages.size(); ++i) {
    if (can::kMessages[i].id == id) return i;
  }
  throw std::logic_error("id not in the protocol");
}

}  // namespace

PlantNodes::PlantNodes(const bus::Topology& topology, const PlantNodesConfig& config)
    : buses_(topology.buses.size()), bus_of_id_(can::kMaxStandardId + 1, 0), config_(config) {
  if (buses_ == 0) throw std::runtime_error("the topology has no bus");
  bus::worst_case_load(topology);  // checks every device node sits on one bus
  for (const can::MessageSpec& m : can::kMessages) {
    for (std::size_t b = 0; b < buses_; ++b) {
      if (bus::carries(topology.buses[b], m)) {
        bus_of_id_[m.id] = b;
        break;
      }
    }
  }
}

std::size_t PlantNodes::bus_of(std::uint16_t id) const { return bus_of_id_.at(id); }

void PlantNodes::emit(std::uint32_t tick, const plant::SensorReadings& r, std::vector<BusFrame>& out) {
  const auto send = [&](can::Frame f) { out.emplace_back(bus_of(f.id), f); };
  // SYNC on every bus (one alive counter per bus would be the real master's; the frame is the same).
  can::E2eSender& sync_tx = tx_[table_index(can::kIdSync)];
  const can::Frame sync = can::encode(can::Sync{tick}, sync_tx);
  for (std::size_t b = 0; b < buses_; ++b) out.emplace_back(b, sync);
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    const std::size_t leg = j / robot::kJointsPerLeg;
    can::ServoFeedback fb;
    fb.joint = static_cast<std::uint8_t>(j);
    const Leg& l = legs_[leg];
    const bool applying = l.valid && l.command.enable && !estopped_ && tick - l.tick <= config_.command_timeout_ticks;
    fb.status = static_cast<std::uint8_t>((applying ? can::kServoEnabled : 0) | (l.valid && tick - l.tick > config_.command_timeout_ticks ? can::kServoTimedOut : 0));
    fb.angle = can::quantize<std::int16_t>(r.q_rad[j], can::kAngleLsb_rad);
    fb.velocity = can::quantize<std::int16_t>(r.qd_rad_s[j], can::kRateLsb_rad_s);
    fb.torque = can::quantize<std::int16_t>(r.tau_Nm[j], can::kTorqueLsb_Nm);
    send(can::encode(fb, tx_[table_index(fb.joint + can::kIdServoFeedback)]));
  }
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const can::Foot f{static_cast<std::uint8_t>(leg), r.foot_contact[leg], can::quantize<std::uint16_t>(r.foot_force_N[leg], can::kForceLsb_N)};
    send(can::encode(f, tx_[table_index(can::foot_id(leg))]));
  }
  if (tick % 4 == 0) {
    can::ImuTriple att, rate, acc;
    for (int k = 0; k < 3; ++k) {
      att.v[static_cast<std::size_t>(k)] = can::quantize<std::int16_t>(r.rpy_rad[k], can::kAngleLsb_rad);
      rate.v[static_cast<std::size_t>(k)] = can::quantize<std::int16_t>(r.angular_rate_rad_s[k], can::kRateLsb_rad_s);
      acc.v[static_cast<std::size_t>(k)] = can::quantize<std::int16_t>(r.specific_force_mps2[k], can::kAccelLsb_mps2);
    }
    send(can::encode(can::kIdImuAttitude, att, tx_[table_index(can::kIdImuAttitude)]));
    send(can::encode(can::kIdImuRate, rate, tx_[table_index(can::kIdImuRate)]));
    send(can::encode(can::kIdImuAccel, acc, tx_[table_index(can::kIdImuAccel)]));
  }
  if (tick % 100 == 0) {
    const can::NodeState st = estopped_ ? can::NodeState::kEStopped : can::NodeState::kOperational;
    for (can::Node n : {can::Node::kSimulator, can::servo_node(0), can::servo_node(1), can::servo_node(2), can::servo_node(3),
                        can::servo_node(4), can::servo_node(5), can::Node::kImu}) {
      const can::Heartbeat h{n, st, 0};
      const can::Frame f = can::encode(h, tx_[table_index(can::heartbeat_id(n))]);
      if (n == can::Node::kSimulator) {
        for (std::size_t b = 0; b < buses_; ++b) out.emplace_back(b, f);
      } else {
        send(f);
      }
    }
  }
}

void PlantNodes::on_frame(const can::Frame& f, std::uint32_t tick) {
  ++counters_.frames;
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
    const can::E2eStatus st = l.rx.check(f, can::protection_id(f.id), tick);
    can::LegCommand c;
    if ((st != can::E2eStatus::kOk && st != can::E2eStatus::kFirst) || !can::decode(f, c)) {
      ++counters_.rejected;
      return;
    }
    l.command = c;
    l.valid = true;
    l.fresh = true;
    l.tick = tick;
    l.answered_mod8 = c.tick_mod8;
    return;
  }
  const can::MessageSpec* m = can::find_message(f.id);
  const bool heard = m != nullptr && (m->kind == can::Kind::kHeartbeat || m->kind == can::Kind::kHostMode ||
                                      m->kind == can::Kind::kHostParameter || m->kind == can::Kind::kSync);
  if (!heard) ++counters_.unexpected;  // the plant's own frames come back on no bus; others are not for it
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
    const bool timed_out = !l.valid || tick - l.tick > config_.command_timeout_ticks;
    if (timed_out) ++counters_.timeout_ticks;
    if (!timed_out && l.command.enable && !estopped_) {
      for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) tau[leg * robot::kJointsPerLeg + j] = can::dequantize(l.command.tau[j], can::kTorqueLsb_Nm);
    }
    l.fresh = false;
  }
  return tau;
}

const PlantNodesCounters& PlantNodes::counters() {
  counters_.command_e2e = {};
  for (const Leg& l : legs_) counters_.command_e2e += l.rx.counters();
  return counters_;
}

}  // namespace boogie::nodes
