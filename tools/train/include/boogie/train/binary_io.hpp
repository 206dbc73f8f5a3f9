// The training files' binary layout: little-endian PODs, length-prefixed strings and arrays, an
// 8-byte magic and a version in front and a CRC-32 (zlib) of everything before it at the end.
// A reader that meets a wrong magic, version, CRC or a short file throws std::runtime_error with
// a one-line message naming the file and the fault.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "boogie/train/mlp.hpp"

namespace boogie::train {

class BinaryWriter {
 public:
  BinaryWriter(const char (&magic)[9], std::uint32_t version);
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof(T));
  }
  void put_string(const std::string& s);
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_matrix(const Matrix& m);
  void put_mlp(const Mlp& net);
  /// The bytes with the CRC-32 appended.
  std::string finish() const;

 private:
  std::string bytes_;
};

class BinaryReader {
 public:
  /// Reads `path` whole and checks its magic, version and CRC.
  BinaryReader(const std::filesystem::path& path, const char (&magic)[9], std::uint32_t version, const std::string& what);
  /// The same checks on a file's bytes already in memory; `label` heads every message (the path
  /// constructor's is "WHAT 'PATH'").
  static BinaryReader from_bytes(std::string bytes, const char (&magic)[9], std::uint32_t version, const std::string& label);
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string get_string();
  template <class T>
  std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    if (n > (bytes_.size() - at_) / sizeof(T)) fail("an array runs past the end");
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), bytes_.data() + at_, n * sizeof(T));  // an empty vector's data() may be null: memcpy(null, .., 0) is UB
    at_ += n * sizeof(T);
    return v;
  }
  Matrix get_matrix();
  /// Reads into `net`, which must have the same layer sizes.
  void get_mlp_into(Mlp& net);
  Mlp get_mlp();
  [[noreturn]] void fail(const std::string& why) const;

 private:
  explicit BinaryReader(std::string label) : label_(std::move(label)) {}
  /// Checks the magic, version and CRC of bytes_ and strips the CRC.
  void check(const char (&magic)[9], std::uint32_t version);
  void need(std::size_t n) const {
    if (bytes_.size() - at_ < n) fail("truncated");
  }
  std::string bytes_;
  std::size_t at_ = 0;
  std::string label_;
};

/// CRC-32 (zlib's) of `n` bytes.
std::uint32_t crc32_of(const void* data, std::size_t n);

}  // namespace boogie::train
