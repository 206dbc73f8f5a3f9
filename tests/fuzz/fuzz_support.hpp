// What every fuzz target shares: the one place that says which exceptions count as a decoder's
// orderly refusal (std::runtime_error, std::invalid_argument), a CRC-32 fix-up so that mutated
// inputs get past a file's checksum to the parser behind it, and a per-process temporary file for
// readers that only take a path.
#pragma once

#include <unistd.h>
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

/// `bytes` with its last 4 bytes replaced by the zlib CRC-32 of the others (little-endian), the
/// checksum every Boogie file format ends with.
inline std::string with_crc32(const std::uint8_t* data, std::size_t size) {
  std::string s(reinterpret_cast<const char*>(data), size);
  if (s.size() < 4) return s;
  const auto crc = static_cast<std::uint32_t>(::crc32(0L, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size() - 4)));
  std::memcpy(s.data() + s.size() - 4, &crc, 4);
  return s;
}

/// A file in /tmp that this process rewrites with each input (for readers that take a path).
class TempFile {
 public:
  explicit TempFile(const char* suffix) : path_("/tmp/boogie-fuzz-" + std::to_string(::getpid()) + suffix) {}
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& write(const std::uint8_t* data, std::size_t size) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (f == nullptr) finding("cannot write the temporary input file");
    if (size > 0 && std::fwrite(data, 1, size, f) != size) finding("cannot write the temporary input file");
    std::fclose(f);
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace boogie::fuzz
