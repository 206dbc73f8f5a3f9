// Which CAN buses there are, what kind each is, and which nodes sit on which — and the
// worst-case load that gives each bus (`boogie busload`).
//
// The firmware and the simulator (the time master, standing in for every servo, foot sensor and
// the IMU) sit on every bus; each device node and the host sit on exactly one. A message is on a
// bus where its sender and a receiver are: a leg's command and feedback on that leg's bus, SYNC
// and the e-stop on every bus.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "boogie/common/can/protocol.hpp"

namespace boogie::bus {

enum class BusKind : std::uint8_t { kClassic, kFd };

struct BusSpec {
  std::string name;  ///< the interface (vcan0, can1) or virtual bus name
  BusKind kind = BusKind::kFd;
  double nominal_bps = 1e6;
  double data_bps = 5e6;  ///< FD data phase; classic buses ignore it
  std::vector<can::Node> nodes;  ///< device nodes and the host; firmware and simulator are implied
};

struct Topology {
  double rate_hz = 1000.0;  ///< control rate: the periods of the message table are in its ticks
  std::vector<BusSpec> buses;

  /// The project's default: three CAN FD buses at 1/5 Mbit/s, two legs on each (the host on the
  /// first, the IMU on the second): ≤ 64% worst case at 1 kHz (docs/ARCHITECTURE.md, "CAN").
  static Topology default_fd();
  /// Six classic 1 Mbit/s buses, one per leg (host and IMU with legs 1 and 3): 76-87% at 1 kHz,
  /// over the limit (the protocol at 1 kHz needs CAN FD, or more classic buses).
  static Topology classic_per_leg();
};

/// Reads a topology: "default", "classic-per-leg", or a JSON file
/// {"rate_hz": 1000, "buses": [{"name": "can0", "kind": "fd"|"classic", "nominal_bps": 1e6,
///  "data_bps": 5e6, "nodes": ["servo1", "foot1", "host", ...]}, ...]}.
/// Throws std::runtime_error with a one-line message naming the problem.
Topology load_topology(const std::string& spec);
/// The JSON topology `text` as load_topology reads a file's: the same checks and messages, each
/// headed by `name_for_errors` ("NAME:LINE: field: what"; load_topology passes the path).
Topology load_topology_text(std::string_view text, std::string_view name_for_errors);

/// Node names as the topology file writes them: fw, sim, host, imu, servo1..6, foot1..6.
std::string node_name(can::Node n);
bool parse_node(std::string_view text, can::Node& n);

/// Throws std::runtime_error (one line) unless the topology has a bus, every device node and
/// the host sit on exactly one, and no classic bus carries a frame over 8 bytes.
void validate(const Topology& t);

/// Whether message `m` travels on bus `b` of topology `t`.
bool carries(const BusSpec& b, const can::MessageSpec& m);

/// For every standard id, the index of the first bus of `t` that carries it (0 for ids no bus
/// carries): the bus a node sends that frame on. A message every bus carries (SYNC, e-stop,
/// the firmware's and the simulator's heartbeats) is sent on each by its sender, not through this.
std::vector<std::size_t> bus_by_id(const Topology& t);

struct MessageLoad {
  const can::MessageSpec* message;
  double frames_per_s;
  double frame_s;  ///< worst-case time on the bus per frame
};

struct BusLoad {
  BusSpec bus;  ///< a copy: the result outlives the topology it came from
  std::vector<MessageLoad> messages;
  double frames_per_s = 0.0;
  double bits_per_s = 0.0;  ///< nominal-equivalent: busy time × nominal rate
  double load = 0.0;        ///< busy fraction of the bus, worst case (1 = saturated)
};

/// Worst-case load of every bus of a topology that validate() accepts (it is called first).
std::vector<BusLoad> worst_case_load(const Topology& t);

}  // namespace boogie::bus
