// The QEMU boards' CAN driver (a core::CanDriver): they have no CAN controller, so received
// frames come from a stimulus buffer that QEMU loads into memory (-device loader, made by
// tests/mcu/make_stimulus.py from a recorded SIL run), and sent frames are only counted and
// hashed. Portable code over a byte buffer: the host build of the replay reads the same file
// through it.
//
// latch() stands in for the bus between two ticks: it moves the next bus tick's frames (the
// SYNCs and what follows them, up to the next tick's SYNC) into the receive queue, as a CAN
// controller's receive interrupt fills its FIFO; receive() then hands them out in place.
//
// Buffer: u8[8] "BGSTIM01", u32 count, u32 0, then count records of u16 id, u8 bus, u8 length,
// u8[8] data, u32 0 (little-endian).
#pragma once

#include <array>
#include <cstdint>
#include <cstring>

#include "boogie/common/can/frame.hpp"
#include "boogie/common/can/protocol.hpp"

namespace boogie::mps2 {

class StimulusCan {
 public:
  static constexpr std::size_t kHeaderBytes = 16;
  static constexpr std::size_t kRecordBytes = 16;
  /// Frames one bus tick may bring (28 in the default topology, 40 on a heartbeat tick).
  static constexpr std::size_t kMaxFramesPerTick = 64;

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
  /// Frames beyond kMaxFramesPerTick in one bus tick, left out (none expected).
  std::uint32_t dropped() const { return dropped_; }

  /// The next bus tick's frames into the receive queue (what is still queued is dropped); false
  /// once the recording has ended.
  bool latch() {
    held_ = 0;
    next_ = 0;
    bool past_sync = false;
    for (; record_ < count_; ++record_) {
      const std::uint8_t* r = bytes_ + kHeaderBytes + static_cast<std::size_t>(record_) * kRecordBytes;
      std::uint16_t id = 0;
      std::memcpy(&id, r, 2);
      const bool sync = id == can::kIdSync;
      if (sync && past_sync) break;
      past_sync = past_sync || !sync;
      if (held_ == frames_.size()) {
        ++dropped_;
        continue;
      }
      can::Frame& f = frames_[held_];
      f.id = id;
      f.fd = false;
      f.len = r[3] <= can::kClassicMaxData ? r[3] : can::kClassicMaxData;
      // All eight record bytes (zero past the length), as a controller's mailbox is read whole;
      // bytes 8.. of `f` are not touched: no frame of the stimulus reaches them.
      std::memcpy(f.data.data(), r + 4, can::kClassicMaxData);
      buses_[held_++] = r[2];
    }
    return held_ > 0;
  }

  const can::Frame* receive(std::size_t& bus) {
    if (next_ == held_) return nullptr;
    bus = buses_[next_];
    return &frames_[next_++];
  }

  void send(std::size_t bus, const can::Frame& f) {
    ++sent_;
    add(static_cast<std::uint32_t>(bus));
    add(f.id);
    for (std::size_t i = 0; i < f.len; ++i) add(f.data[i]);
  }

 private:
  void add(std::uint32_t v) { hash_ = (hash_ ^ v) * 16777619U; }  // FNV-1a per value

  const std::uint8_t* bytes_;
  std::uint32_t count_ = 0;
  std::uint32_t record_ = 0;
  std::uint32_t sent_ = 0;
  std::uint32_t hash_ = 2166136261U;
  std::uint32_t dropped_ = 0;
  bool valid_ = false;
  std::array<can::Frame, kMaxFramesPerTick> frames_{};
  std::array<std::uint8_t, kMaxFramesPerTick> buses_{};
  std::size_t held_ = 0;
  std::size_t next_ = 0;
};

}  // namespace boogie::mps2
