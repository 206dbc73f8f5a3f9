// What every fuzz target shares: the one place that says which exceptions count as a decoder's
// orderly refusal (std::runtime_error, std::invalid_argument), and a CRC-32 fix-up so that
// mutated inputs get past a file's checksum to the parser behind it. Every target feeds its
// decoder from memory (no temporary files).
#pragma once

#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace boogie::fuzz {

/// Runs `decode`; a std::runtime_error or std::invalid_argument is the decoder refusing the input
/// (fine). Any other exception escapes to libFuzzer, which reports it as a crash: a finding.
template <class F>
bool refused(F&& decode) {
  try {
    decode();
    return false;
  } catch (const std::runtime_error&) {
    return true;
  } catch (const std::invalid_argument&) {
    return true;
  }
}

/// A property of the decoded input does not hold: a finding (libFuzzer saves the input).
[[noreturn]] inline void finding(const char* what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what);
  std::abort();
}

/// Replaces the last 4 of `size` bytes by the zlib CRC-32 of the others (little-endian), the
/// checksum every Boogie file format ends with (fewer than 4 bytes: left as they are).
inline void fix_crc32(void* bytes, std::size_t size) {
  if (size < 4) return;
  auto* p = static_cast<unsigned char*>(bytes);
  const auto crc = static_cast<std::uint32_t>(::crc32(0L, p, static_cast<uInt>(size - 4)));
  std::memcpy(p + size - 4, &crc, 4);
}

/// A copy of `data` with its CRC-32 made right (fix_crc32).
inline std::string with_crc32(const std::uint8_t* data, std::size_t size) {
  std::string s(reinterpret_cast<const char*>(data), size);
  fix_crc32(s.data(), s.size());
  return s;
}

}  // namespace boogie::fuzz
