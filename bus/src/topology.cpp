#include "boogie/bus/topology.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "boogie/bus/timing.hpp"

namespace boogie::bus {

namespace {

using can::Node;

bool on_every_bus(Node n) { return n == Node::kFirmware || n == Node::kSimulator; }

bool has(const BusSpec& b, Node n) { return on_every_bus(n) || std::find(b.nodes.begin(), b.nodes.end(), n) != b.nodes.end(); }

/// Every node that must sit on exactly one bus.
std::vector<Node> device_nodes() {
  std::vector<Node> nodes{Node::kHost, Node::kImu};
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    nodes.push_back(can::servo_node(leg));
    nodes.push_back(can::foot_node(leg));
  }
  return nodes;
}

BusSpec fd_bus(std::string name, std::vector<Node> nodes) {
  return {std::move(name), BusKind::kFd, 1e6, 5e6, std::move(nodes)};
}

std::vector<Node> leg_nodes(std::size_t leg) { return {can::servo_node(leg), can::foot_node(leg)}; }

}  // namespace

Topology Topology::default_fd() {
  Topology t;
  for (std::size_t b = 0; b < 3; ++b) {
    std::vector<Node> nodes = leg_nodes(2 * b);
    const std::vector<Node> second = leg_nodes(2 * b + 1);
    nodes.insert(nodes.end(), second.begin(), second.end());
    if (b == 0) nodes.push_back(Node::kHost);
    if (b == 1) nodes.push_back(Node::kImu);
    t.buses.push_back(fd_bus("can" + std::to_string(b), nodes));
  }
  return t;
}

Topology Topology::classic_per_leg() {
  Topology t;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    std::vector<Node> nodes = leg_nodes(leg);
    if (leg == 0) nodes.push_back(Node::kHost);
    if (leg == 2) nodes.push_back(Node::kImu);
    t.buses.push_back({"can" + std::to_string(leg), BusKind::kClassic, 1e6, 1e6, nodes});
  }
  return t;
}

std::string node_name(Node n) {
  switch (n) {
    case Node::kFirmware: return "fw";
    case Node::kSimulator: return "sim";
    case Node::kHost: return "host";
    case Node::kImu: return "imu";
    default: break;
  }
  const auto v = static_cast<unsigned>(n);
  if (v >= 0x10 && v < 0x10 + robot::kNumLegs) return "servo" + std::to_string(v - 0x10 + 1);
  if (v >= 0x18 && v < 0x18 + robot::kNumLegs) return "foot" + std::to_string(v - 0x18 + 1);
  return "node" + std::to_string(v);
}

bool parse_node(std::string_view text, Node& n) {
  for (Node candidate : {Node::kFirmware, Node::kSimulator, Node::kHost, Node::kImu}) {
    if (text == node_name(candidate)) {
      n = candidate;
      return true;
    }
  }
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    for (Node candidate : {can::servo_node(leg), can::foot_node(leg)}) {
      if (text == node_name(candidate)) {
        n = candidate;
        return true;
      }
    }
  }
  return false;
}

Topology load_topology(const std::string& spec) {
  if (spec == "default") return Topology::default_fd();
  if (spec == "classic-per-leg") return Topology::classic_per_leg();
  std::ifstream in(spec);
  if (!in) throw std::runtime_error("topology '" + spec + "' is neither default, classic-per-leg nor a readable file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("topology " + spec + ": not JSON (" + std::string(e.what()) + ")");
  }
  Topology t;
  try {
    t.rate_hz = j.value("rate_hz", 1000.0);
    if (!(t.rate_hz >= 1.0 && t.rate_hz <= 10000.0)) throw std::runtime_error("rate_hz must be in [1, 10000]");
    for (const auto& jb : j.at("buses")) {
      BusSpec b;
      b.name = jb.at("name").get<std::string>();
      const std::string kind = jb.value("kind", std::string("fd"));
      if (kind == "classic") b.kind = BusKind::kClassic;
      else if (kind != "fd") throw std::runtime_error("bus " + b.name + ": kind must be classic or fd, got " + kind);
      b.nominal_bps = jb.value("nominal_bps", 1e6);
      b.data_bps = jb.value("data_bps", b.kind == BusKind::kFd ? 5e6 : b.nominal_bps);
      if (!(b.nominal_bps >= 1e4 && b.nominal_bps <= 1e6)) throw std::runtime_error("bus " + b.name + ": nominal_bps must be in [1e4, 1e6]");
      if (!(b.data_bps >= b.nominal_bps && b.data_bps <= 1.2e7)) throw std::runtime_error("bus " + b.name + ": data_bps must be in [nominal_bps, 1.2e7]");
      for (const auto& jn : jb.at("nodes")) {
        const std::string name = jn.get<std::string>();
        Node n{};
        if (!parse_node(name, n)) throw std::runtime_error("bus " + b.name + ": unknown node '" + name + "'");
        if (on_every_bus(n)) throw std::runtime_error("bus " + b.name + ": " + name + " sits on every bus; do not list it");
        b.nodes.push_back(n);
      }
      t.buses.push_back(b);
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("topology " + spec + ": " + std::string(e.what()));
  }
  return t;
}

bool carries(const BusSpec& b, const can::MessageSpec& m) {
  switch (m.kind) {
    case can::Kind::kEStop:
    case can::Kind::kSync: return true;
    case can::Kind::kLegCommand: return has(b, can::servo_node(m.id - can::kIdLegCommand));
    case can::Kind::kHostMode:
    case can::Kind::kHostParameter: return has(b, Node::kHost);
    case can::Kind::kServoFeedback: return has(b, can::servo_node((m.id - can::kIdServoFeedback) / robot::kJointsPerLeg));
    case can::Kind::kFoot: return has(b, can::foot_node(m.id - can::kIdFoot));
    case can::Kind::kImuAttitude:
    case can::Kind::kImuRate:
    case can::Kind::kImuAccel: return has(b, Node::kImu);
    case can::Kind::kHeartbeat: return has(b, m.sender);
  }
  return false;
}

void validate(const Topology& t) {
  if (t.buses.empty()) throw std::runtime_error("the topology has no bus");
  for (Node n : device_nodes()) {
    const auto count = std::count_if(t.buses.begin(), t.buses.end(), [&](const BusSpec& b) { return has(b, n); });
    if (count != 1) {
      throw std::runtime_error("node " + node_name(n) + " sits on " + std::to_string(count) + " buses (it must sit on exactly one)");
    }
  }
  for (const BusSpec& b : t.buses) {
    for (const can::MessageSpec& m : can::kMessages) {
      if (b.kind == BusKind::kClassic && carries(b, m) && m.len > can::kClassicMaxData) {
        throw std::runtime_error("bus " + b.name + " is classic CAN but carries " + std::to_string(m.len) + "-byte frames");
      }
    }
  }
}

std::vector<BusLoad> worst_case_load(const Topology& t) {
  validate(t);
  std::vector<BusLoad> loads;
  for (const BusSpec& b : t.buses) {
    BusLoad l;
    l.bus = b;
    double busy_s_per_s = 0.0;
    for (const can::MessageSpec& m : can::kMessages) {
      if (!carries(b, m)) continue;
      const double per_s = t.rate_hz / m.period_ticks;
      const double frame_s = b.kind == BusKind::kClassic ? classic_frame_s(m.len, b.nominal_bps)
                                                          : fd_frame_s(can::fd_frame_length(m.len), b.nominal_bps, b.data_bps);
      l.messages.push_back({&m, per_s, frame_s});
      l.frames_per_s += per_s;
      busy_s_per_s += per_s * frame_s;
    }
    l.load = busy_s_per_s;
    l.bits_per_s = busy_s_per_s * b.nominal_bps;
    loads.push_back(l);
  }
  return loads;
}

std::vector<std::size_t> bus_by_id(const Topology& t) {
  std::vector<std::size_t> bus(can::kMaxStandardId + 1, 0);
  for (const can::MessageSpec& m : can::kMessages) {
    for (std::size_t b = 0; b < t.buses.size(); ++b) {
      if (carries(t.buses[b], m)) {
        bus[m.id] = b;
        break;
      }
    }
  }
  return bus;
}

}  // namespace boogie::bus
