// The virtual bus's message between a node and the server: one frame and its delivery time.
#pragma once

#include <cstdint>
#include <cstring>

#include "boogie/common/can/frame.hpp"

namespace boogie::bus {

inline constexpr std::uint8_t kWireFd = 0x1;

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
