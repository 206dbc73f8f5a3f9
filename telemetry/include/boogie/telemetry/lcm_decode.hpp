// Decoding a logged message without trusting the lengths inside it. LCM 1.3's generated decoders
// size a string or a variable-length array from the length the message carries before checking
// it against the bytes there are: a string length of 0 or below throws std::length_error, and an
// array length n asks for n elements (2^31 doubles: 16 GiB) before the bytes run out. Found by
// tests/fuzz/fuzz_lcm_log (bus_stats_t's and policy_action_t's, then host_command_t's once the
// corpus held a commanded walk). decode_checked refuses such a message first, as a decode failure
// (-1). Every type with a string or a variable-length array has its overload here.
#pragma once

#include <cstdint>

#include "boogie_lcm/bus_stats_t.hpp"
#include "boogie_lcm/host_command_t.hpp"
#include "boogie_lcm/policy_action_t.hpp"
#include "boogie_lcm/world_t.hpp"

namespace boogie::telemetry {

namespace detail {

/// The big-endian int32 at `at` of an encoded message, or -1 past its end.
inline std::int64_t lcm_int32_at(const void* data, int len, std::int64_t at) {
  if (at < 0 || at + 4 > len) return -1;
  const auto* p = static_cast<const std::uint8_t*>(data) + at;
  return static_cast<std::int32_t>((std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3]);
}

// Every encoded message starts with its 8-byte type hash; these types then have an int64 utime.
inline constexpr int kAfterHashAndUtime = 16;

/// Where the string at `at` ends (its int32 length, the NUL included, in [1, the bytes after it],
/// then the bytes), or -1 if it does not fit (or `at` is -1).
inline std::int64_t string_end(const void* data, int len, std::int64_t at) {
  const std::int64_t n = lcm_int32_at(data, len, at);
  return n >= 1 && n <= len - at - 4 ? at + 4 + n : -1;
}

}  // namespace detail

/// Fixed-size types: nothing to check.
template <class Msg>
bool lengths_fit(const Msg&, const void*, int) {
  return true;
}
/// policy_action_t: n in [0, the doubles the remaining bytes hold].
inline bool lengths_fit(const boogie_lcm::policy_action_t&, const void* data, int len) {
  const std::int64_t n = detail::lcm_int32_at(data, len, detail::kAfterHashAndUtime);
  return n >= 0 && n <= (len - detail::kAfterHashAndUtime - 4) / 8;
}
/// bus_stats_t: the bus name fits.
inline bool lengths_fit(const boogie_lcm::bus_stats_t&, const void* data, int len) {
  return detail::string_end(data, len, detail::kAfterHashAndUtime) >= 0;
}
/// world_t: the terrain's spec fits.
inline bool lengths_fit(const boogie_lcm::world_t&, const void* data, int len) {
  return detail::string_end(data, len, detail::kAfterHashAndUtime) >= 0;
}
/// host_command_t: the action, the gait and (after vx and ωz, 16 bytes) the mode fit.
inline bool lengths_fit(const boogie_lcm::host_command_t&, const void* data, int len) {
  const std::int64_t gait = detail::string_end(data, len, detail::kAfterHashAndUtime);
  const std::int64_t doubles = detail::string_end(data, len, gait);
  return detail::string_end(data, len, doubles < 0 ? -1 : doubles + 16) >= 0;
}

/// m.decode(data, 0, len), or -1 for a message whose lengths do not fit its bytes.
template <class Msg>
int decode_checked(Msg& m, const void* data, int len) {
  return lengths_fit(m, data, len) ? m.decode(data, 0, len) : -1;
}

}  // namespace boogie::telemetry
