// The virtual bus's messages between a node and the server, and the wire arithmetic the bus, the
// proxy and the local bus share. A message (one SOCK_SEQPACKET record) holds 1 to
// kMaxFramesPerMessage WireFrames back to back. A node on all of a server's buses connects once
// (a group connection, each frame tagged with its bus): it sends a tick's frames for every bus in
// one message, and the server hands it what a pass over the wires delivered in one, so that a
// tick costs one message per direction instead of one per frame.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <optional>

#include "boogie/bus/port.hpp"
#include "boogie/bus/timing.hpp"
#include "boogie/bus/topology.hpp"
#include "boogie/common/can/frame.hpp"
#include "boogie/common/can/protocol.hpp"

namespace boogie::bus {

inline constexpr std::uint8_t kWireFd = 0x1;
/// A withheld notice (faults.hpp): the frame of this id due now is not coming; no data.
inline constexpr std::uint8_t kWireWithheld = 0x2;
/// A frame delivered past the deadline of the tick it arrives in (faults.hpp).
inline constexpr std::uint8_t kWireLate = 0x4;

struct WireFrame {
  std::uint16_t id;
  std::uint8_t len;
  std::uint8_t flags;
  std::uint8_t data[can::kFdMaxData];
  std::uint8_t bus;    ///< on a group connection (one socket for all of a server's buses): the bus index
  std::uint64_t t_ns;  ///< set by the server: end of the frame's transmission
};

/// Frames one message holds at most (a tick brings 14 to a bus of the default topology).
inline constexpr std::size_t kMaxFramesPerMessage = 64;

inline WireFrame to_wire(const can::Frame& f) {
  WireFrame w{};
  w.id = f.id;
  w.len = f.len;
  w.flags = f.fd ? kWireFd : 0;
  std::memcpy(w.data, f.data.data(), f.data.size());
  return w;
}

inline can::Frame from_wire(const WireFrame& w) {
  can::Frame f;
  f.id = w.id;
  f.len = w.len;
  f.fd = (w.flags & kWireFd) != 0;
  std::memcpy(f.data.data(), w.data, f.data.size());
  return f;
}

/// A received frame with its marks (withheld, late) and time, as a WireFrame and back.
inline WireFrame to_wire(const Received& r) {
  WireFrame w = to_wire(r.frame);
  if (r.withheld) w.flags |= kWireWithheld;
  if (r.late) w.flags |= kWireLate;
  w.t_ns = r.t_ns;
  return w;
}
inline Received received_of(const WireFrame& w) {
  Received r;
  r.frame = from_wire(w);
  r.t_ns = w.t_ns;
  r.withheld = (w.flags & kWireWithheld) != 0;
  r.late = (w.flags & kWireLate) != 0;
  return r;
}

/// The tick a SYNC frame names (the time master's count, as common/can decodes it); none for
/// another frame or a notice.
inline std::optional<std::uint32_t> sync_tick(const WireFrame& w) {
  can::Sync s;
  if (w.id != can::kIdSync || (w.flags & kWireWithheld) != 0 || !can::decode(from_wire(w), s)) return std::nullopt;
  return s.tick;
}

/// A frame's worst-case time on a bus of `spec`'s bit rates [ns].
inline std::uint64_t wire_frame_ns(const WireFrame& w, const BusSpec& spec) {
  const bool fd = (w.flags & kWireFd) != 0;
  const double s = fd ? fd_frame_s(can::fd_frame_length(w.len), spec.nominal_bps, spec.data_bps) : classic_frame_s(w.len, spec.nominal_bps);
  return static_cast<std::uint64_t>(s * 1e9 + 0.5);
}

/// A lock-stepped bus's clock where no wire orders the frames (the proxy's segments, the local
/// bus): each frame starts where the last ended, and no earlier than its tick's start at SYNC.
struct LockStepClock {
  std::uint64_t now_ns = 0;  ///< the end of the last frame
  /// Carries `w`: returns its start [ns]; now_ns becomes its end.
  std::uint64_t carry(const WireFrame& w, const BusSpec& spec, std::uint64_t tick_period_ns) {
    if (const std::optional<std::uint32_t> tick = sync_tick(w)) now_ns = std::max(now_ns, *tick * tick_period_ns);
    const std::uint64_t start = now_ns;
    now_ns += wire_frame_ns(w, spec);
    return start;
  }
};

}  // namespace boogie::bus
