// A CAN frame as the protocol sees it: 11-bit id, up to 64 data bytes, classic or FD framing.
// Portable: no heap, no OS headers; the bus backends translate it to SocketCAN's structs.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace boogie::can {

inline constexpr std::size_t kClassicMaxData = 8;
inline constexpr std::size_t kFdMaxData = 64;
inline constexpr std::uint16_t kMaxStandardId = 0x7FF;

struct Frame {
  std::uint16_t id = 0;  ///< 11-bit base id; lower wins arbitration
  std::uint8_t len = 0;  ///< data bytes; for FD one of 0-8, 12, 16, 20, 24, 32, 48, 64
  bool fd = false;       ///< sent with CAN FD framing (and bit-rate switch)
  std::array<std::uint8_t, kFdMaxData> data{};
};

/// The length an FD frame must have to carry n data bytes (FD lengths above 8 come in steps).
constexpr std::size_t fd_frame_length(std::size_t n) {
  if (n <= 8) return n;
  constexpr std::array<std::size_t, 7> kSteps{12, 16, 20, 24, 32, 48, 64};
  for (std::size_t s : kSteps) {
    if (n <= s) return s;
  }
  return kFdMaxData;
}

/// Whether `len` is a length a frame can have (classic: 0-8; FD: the DLC lengths).
constexpr bool valid_length(std::size_t len, bool fd) {
  return fd ? (len <= kFdMaxData && fd_frame_length(len) == len) : len <= kClassicMaxData;
}

}  // namespace boogie::can
