// The QEMU boards' CAN driver: they have no CAN controller, so received frames come from a
// stimulus buffer that QEMU loads into memory (-device loader, made by tests/mcu/make_stimulus.py
// from a recorded SIL run), and sent frames are only counted and hashed. Portable code over a
// byte buffer: the host build of the replay reads the same file through it.
//
// Buffer: u8[8] "BGSTIM01", u32 count, u32 0, then count records of u16 id, u8 bus, u8 length,
// u8[8] data, u32 0 (little-endian).
#pragma once

#include <cstdint>
#include <cstring>

#include "boogie/core/can_driver.hpp"

namespace boogie::mps2 {

class StimulusCan final : public core::CanDriver {
 public:
  static constexpr std::size_t kHeaderBytes = 16;
  static constexpr std::size_t kRecordBytes = 16;

  /// `bytes` must stay valid; an unknown magic gives a driver with no frames (valid() false).
  StimulusCan(const std::uint8_t* bytes, std::size_t size) : bytes_(bytes) {
    if (size < kHeaderBytes || std::memcmp(bytes, "BGSTIM01", 8) != 0) return;
    std::uint32_t n = 0;
    std::memcpy(&n, bytes + 8, 4);
    if ((size - kHeaderBytes) / kRecordBytes < n) return;
    count_ = n;
    valid_ = true;
  }

  bool valid() const { return valid_; }
  std::uint32_t count() const { return count_; }
  std::uint32_t sent() const { return sent_; }
  std::uint32_t sent_hash() const { return hash_; }

  bool receive(can::Frame& f, std::size_t& bus) override {
    if (next_ >= count_) return false;
    const std::uint8_t* r = bytes_ + kHeaderBytes + static_cast<std::size_t>(next_++) * kRecordBytes;
    std::uint16_t id = 0;
    std::memcpy(&id, r, 2);
    f.id = id;
    f.fd = false;
    bus = r[2];
    f.len = r[3] <= can::kClassicMaxData ? r[3] : can::kClassicMaxData;
    // All eight record bytes (zero past the length), as a controller's mailbox is read whole;
    // bytes 8.. of `f` are not touched: no frame of the stimulus reaches them.
    std::memcpy(f.data.data(), r + 4, can::kClassicMaxData);
    return true;
  }

  void send(std::size_t bus, const can::Frame& f) override {
    ++sent_;
    add(static_cast<std::uint32_t>(bus));
    add(f.id);
    for (std::size_t i = 0; i < f.len; ++i) add(f.data[i]);
  }

 private:
  void add(std::uint32_t v) { hash_ = (hash_ ^ v) * 16777619U; }  // FNV-1a per value

  const std::uint8_t* bytes_;
  std::uint32_t count_ = 0;
  std::uint32_t next_ = 0;
  std::uint32_t sent_ = 0;
  std::uint32_t hash_ = 2166136261U;
  bool valid_ = false;
};

}  // namespace boogie::mps2
