// End-to-end protection of periodic frames, in the spirit of AUTOSAR E2E profile 1/11:
// CRC-8 SAE J1850 over a 16-bit data id and the payload, plus a 4-bit alive counter.
//
// Layout (every protected frame): byte 0 = CRC, byte 1 bits 0-3 = counter (0..14, as profile 1;
// 15 is never sent), byte 1 bits 4-7 = a nibble the message may use. The CRC covers the data id
// (low byte, then high byte) and bytes 1..len-1. The data id is the CAN id with the protocol
// version above it, so a frame from another protocol version fails the CRC.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "boogie/common/can/frame.hpp"

namespace boogie::can {

inline constexpr std::uint8_t kCounterModulo = 15;  ///< counters run 0..14
inline constexpr std::size_t kE2eBytes = 2;         ///< CRC byte + counter/nibble byte

namespace detail {

constexpr std::array<std::uint8_t, 256> crc8_j1850_table() {
  std::array<std::uint8_t, 256> t{};
  for (std::size_t i = 0; i < 256; ++i) {
    auto c = static_cast<unsigned>(i);
    for (int b = 0; b < 8; ++b) c = ((c & 0x80U) != 0U ? (c << 1U) ^ 0x1DU : c << 1U) & 0xFFU;
    t[i] = static_cast<std::uint8_t>(c);
  }
  return t;
}

}  // namespace detail

/// CRC-8 SAE J1850: polynomial 0x1D, initial 0xFF, final XOR 0xFF ("123456789" gives 0x4B).
class Crc8J1850 {
 public:
  static constexpr std::uint8_t kInit = 0xFF;
  static constexpr std::uint8_t kXorOut = 0xFF;

  static constexpr std::uint8_t update(std::uint8_t crc, std::uint8_t byte) { return kTable[crc ^ byte]; }

  template <std::size_t N>
  static constexpr std::uint8_t of(const std::array<std::uint8_t, N>& bytes, std::size_t n) {
    std::uint8_t crc = kInit;
    for (std::size_t i = 0; i < n && i < N; ++i) crc = update(crc, bytes[i]);
    return static_cast<std::uint8_t>(crc ^ kXorOut);
  }

 private:
  static constexpr std::array<std::uint8_t, 256> kTable = detail::crc8_j1850_table();
};

/// The data id of a CAN id under `protocol_version` (0..31).
constexpr std::uint16_t data_id(std::uint16_t can_id, std::uint8_t protocol_version) {
  return static_cast<std::uint16_t>((static_cast<unsigned>(protocol_version) << 11) | (can_id & kMaxStandardId));
}

/// The CRC a protected frame must carry in byte 0.
constexpr std::uint8_t e2e_crc(const Frame& f, std::uint16_t id16) {
  std::uint8_t crc = Crc8J1850::kInit;
  crc = Crc8J1850::update(crc, static_cast<std::uint8_t>(id16 & 0xFFU));
  crc = Crc8J1850::update(crc, static_cast<std::uint8_t>(id16 >> 8));
  if (f.len == kClassicMaxData) {  // every periodic message of the protocol: a fixed count, unrolled
#pragma GCC unroll 7
    for (std::size_t i = 1; i < kClassicMaxData; ++i) crc = Crc8J1850::update(crc, f.data[i]);
  } else {
    const std::size_t n = f.len < f.data.size() ? f.len : f.data.size();
    for (std::size_t i = 1; i < n; ++i) crc = Crc8J1850::update(crc, f.data[i]);
  }
  return static_cast<std::uint8_t>(crc ^ Crc8J1850::kXorOut);
}

constexpr std::uint8_t e2e_counter(const Frame& f) { return static_cast<std::uint8_t>(f.data[1] & 0x0FU); }
constexpr std::uint8_t e2e_nibble(const Frame& f) { return static_cast<std::uint8_t>(f.data[1] >> 4); }

/// The frame's protection holds: long enough, a counter in range and the right CRC (what a
/// receiver checks before the sequence; a lock-step gate reads a refused SYNC's place by it).
constexpr bool e2e_intact(const Frame& f, std::uint16_t id16) {
  return f.len >= kE2eBytes && e2e_counter(f) < kCounterModulo && f.data[0] == e2e_crc(f, id16);
}

/// Sender side: one per protected message a node sends.
class E2eSender {
 public:
  /// Writes counter, `nibble` and CRC into `f` (whose payload bytes 2.. are already set), then
  /// advances the counter.
  constexpr void protect(Frame& f, std::uint16_t id16, std::uint8_t nibble = 0) {
    f.data[1] = static_cast<std::uint8_t>(((nibble & 0x0FU) << 4) | counter_);
    f.data[0] = e2e_crc(f, id16);
    counter_ = static_cast<std::uint8_t>((counter_ + 1U) % kCounterModulo);
  }
  constexpr std::uint8_t next_counter() const { return counter_; }

 private:
  std::uint8_t counter_ = 0;
};

enum class E2eStatus : std::uint8_t {
  kOk,             ///< next in sequence (possibly after losses, which are counted)
  kFirst,          ///< first frame, or the first after a resynchronisation: accepted
  kCrcError,       ///< CRC mismatch or counter 15: rejected
  kRepeated,       ///< same counter as the last accepted frame: rejected
  kWrongSequence,  ///< too far ahead, or behind (reordered): rejected
};

struct E2eCounters {
  std::uint32_t ok = 0;
  std::uint32_t crc_errors = 0;
  std::uint32_t repeated = 0;
  std::uint32_t lost = 0;            ///< frames missing between two accepted ones
  std::uint32_t wrong_sequence = 0;  ///< reordered or too far ahead
  std::uint32_t stale = 0;           ///< times the stream went stale (see E2eReceiver::stale)

  constexpr E2eCounters& operator+=(const E2eCounters& o) {
    ok += o.ok;
    crc_errors += o.crc_errors;
    repeated += o.repeated;
    lost += o.lost;
    wrong_sequence += o.wrong_sequence;
    stale += o.stale;
    return *this;
  }
};

/// Receiver side: one per protected stream (message id) a node reads.
class E2eReceiver {
 public:
  /// `max_lost` frames may go missing between two accepted ones (profile 1's MaxDeltaCounter − 1);
  /// a bigger jump is a wrong sequence.
  constexpr E2eReceiver() = default;
  explicit constexpr E2eReceiver(std::uint8_t max_lost) : max_lost_(max_lost) {}

  constexpr E2eStatus check(const Frame& f, std::uint16_t id16, std::uint32_t now_tick) {
    if (!e2e_intact(f, id16)) {
      ++counters_.crc_errors;
      return E2eStatus::kCrcError;
    }
    const std::uint8_t c = e2e_counter(f);
    if (!synced_) return accept(c, now_tick, E2eStatus::kFirst);
    const auto delta = static_cast<std::uint8_t>((c + kCounterModulo - last_) % kCounterModulo);
    if (delta == 0) {
      ++counters_.repeated;
      return E2eStatus::kRepeated;
    }
    if (delta <= max_lost_ + 1U) {
      counters_.lost += delta - 1U;
      return accept(c, now_tick, E2eStatus::kOk);
    }
    // A sender that restarted keeps counting from its new value: two frames in a row from there
    // resynchronise. A late (reordered) frame is not followed by its successor, so it never does.
    if (candidate_valid_ && static_cast<std::uint8_t>((candidate_ + 1U) % kCounterModulo) == c) {
      return accept(c, now_tick, E2eStatus::kFirst);
    }
    ++counters_.wrong_sequence;
    candidate_ = c;
    candidate_valid_ = true;
    return E2eStatus::kWrongSequence;
  }

  /// True once no frame has been accepted for more than `timeout_ticks` (or none ever); each
  /// change from fresh to stale is counted once (not the wait for the very first frame).
  constexpr bool stale(std::uint32_t now_tick, std::uint32_t timeout_ticks) {
    const bool is_stale = !synced_ || now_tick - last_tick_ > timeout_ticks;
    if (is_stale && !was_stale_) ++counters_.stale;
    was_stale_ = is_stale;
    return is_stale;
  }

  constexpr const E2eCounters& counters() const { return counters_; }

 private:
  constexpr E2eStatus accept(std::uint8_t c, std::uint32_t now_tick, E2eStatus s) {
    last_ = c;
    last_tick_ = now_tick;
    synced_ = true;
    candidate_valid_ = false;
    ++counters_.ok;
    return s;
  }

  std::uint8_t max_lost_ = 2;
  std::uint8_t last_ = 0;
  std::uint8_t candidate_ = 0;
  bool synced_ = false;
  bool candidate_valid_ = false;
  bool was_stale_ = true;
  std::uint32_t last_tick_ = 0;
  E2eCounters counters_{};
};

}  // namespace boogie::can
