// The virtual bus's message between a node and the server: one frame and its delivery time.
#pragma once

#include <cstdint>
#include <cstring>

#include "boogie/common/can/frame.hpp"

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
  std::uint64_t t_ns;  ///< set by the server: end of the frame's transmission
};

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

}  // namespace boogie::bus
