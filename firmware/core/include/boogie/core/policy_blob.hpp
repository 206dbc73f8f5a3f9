// The exported policy's blob, defined once: what `boogie export` writes (through the Linux port's
// encoder) and what every firmware reads — the Linux port's loader copies it into arrays of its
// own, an MCU can run it in place from flash (the network's arrays point into the blob). Portable:
// no heap, no exceptions, every loop bounded.
//
// Layout, little-endian, every section starting on a 4-byte boundary:
//   u8[8]  magic "BOOGIEQN"
//   u32    version (kPolicyBlobVersion)
//   u8     layers L (1..kMaxPolicyLayers), u8 action space (ActionSpace),
//   u8     residual (0/1), u8 observation layout (kObservationLayout)
//   u16    period_ticks, u16 reserved (0)
//   f32 ×7 μ nominal, μ span, μ max, θ nominal, θ span, θ max [rad], smoothing
//   per layer: u16 rows, u16 cols, u16 stride, u16 reserved (0)
//   per layer: i32 bias[rows]; hidden: i8 shift[rows]; output: f32 out_scale[rows];
//              i16 weights[q15_weight_count(rows, stride)], in the int16 kernel's blocks of rows
//              (q15_weight_index; each section zero-padded to 4 bytes)
//   u32    CRC-32 (the zlib / IEEE 802.3 one) of every byte before it
//
// parse_policy_blob checks what the layout can say: magic, version, CRC, the header's fields, the
// layers' shapes against the firmware's buffers, and that the sizes add up. Whether the network
// fits its observation and actions and cannot overflow is the loader's to check (it needs the
// whole network: fw::QuantisedPolicy::check).
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "boogie/core/policy_io.hpp"
#include "boogie/core/policy_net.hpp"

namespace boogie::core {

static_assert(std::endian::native == std::endian::little, "the blob is read in place: a little-endian machine");

inline constexpr char kPolicyBlobMagic[9] = "BOOGIEQN";
/// 2: the weights in blocks of rows (version 1 had them row by row).
inline constexpr std::uint32_t kPolicyBlobVersion = 2;
/// The observation the network takes: 1 = core::observe's.
inline constexpr std::uint8_t kObservationLayout = 1;
inline constexpr std::size_t kPolicyBlobHeaderBytes = 48;  ///< magic to the seven floats
inline constexpr std::size_t kPolicyBlobLayerHeaderBytes = 8;

/// The CRC-32 of zlib (reflected 0xEDB88320, initial and final all ones), by table: the MCU has
/// no zlib, and the loader's CRC must be the exporter's (Export.TheCoreCrcIsZlibs).
constexpr std::uint32_t crc32(const std::uint8_t* p, std::size_t n) {
  constexpr std::array<std::uint32_t, 256> kTable = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t crc = 0xFFFFFFFFU;
  for (std::size_t i = 0; i < n; ++i) crc = kTable[(crc ^ p[i]) & 0xFFU] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFU;
}

/// The blob's network, viewed in place, and its action mapping.
struct PolicyBlob {
  NetView<std::int16_t> net{};
  ActionMapping mapping{};
};

enum class BlobStatus : std::uint8_t {
  kOk,
  kNotABlob,     ///< no magic
  kTruncated,    ///< shorter than the header
  kVersion,      ///< value: the blob's version
  kCrc,          ///< the CRC does not match (corrupt or truncated)
  kSpace,        ///< value: the unknown action space
  kLayout,       ///< value: the observation layout it was made for
  kLayers,       ///< value: the layer count (not 1..kMaxPolicyLayers)
  kLayerShape,   ///< layer (1-based), rows, cols, stride: beyond the firmware's buffers
  kShort,        ///< shorter than its layer sizes say
  kSize,         ///< value: its size; expected: what its layer sizes say
  kMisaligned,   ///< the bytes do not start on a 4-byte boundary (the arrays are read in place)
};

struct BlobFault {
  BlobStatus status = BlobStatus::kOk;
  std::uint32_t value = 0;
  std::uint32_t layer = 0, rows = 0, cols = 0, stride = 0;  ///< kLayerShape
  std::size_t expected = 0;                                 ///< kSize
};

namespace detail {

template <class T>
T blob_get(const std::uint8_t* bytes, std::size_t at) {
  T v;
  std::memcpy(&v, bytes + at, sizeof(T));
  return v;
}

constexpr std::size_t round4(std::size_t n) { return (n + 3) / 4 * 4; }

}  // namespace detail

/// Reads `size` bytes at `bytes` (4-byte aligned, and kept alive: `out`'s arrays point into them).
/// Set-up code, never inlined: its float-to-double conversions of the mapping stay in a function
/// the MCU build's soft-double check knows (tests/cross/check_soft_double.cmake).
[[gnu::noinline]] inline BlobFault parse_policy_blob(const std::uint8_t* bytes, std::size_t size, PolicyBlob& out) {
  using detail::blob_get;
  BlobFault f;
  if (size < 8 || std::memcmp(bytes, kPolicyBlobMagic, 8) != 0) return {BlobStatus::kNotABlob};
  if (size < 16) return {BlobStatus::kTruncated};
  if (reinterpret_cast<std::uintptr_t>(bytes) % 4 != 0) return {BlobStatus::kMisaligned};
  const auto version = blob_get<std::uint32_t>(bytes, 8);
  if (version != kPolicyBlobVersion) return {BlobStatus::kVersion, version};
  if (blob_get<std::uint32_t>(bytes, size - 4) != crc32(bytes, size - 4)) return {BlobStatus::kCrc};
  const std::size_t end = size - 4;
  if (end < kPolicyBlobHeaderBytes) return {BlobStatus::kShort};
  const std::uint8_t layers = bytes[12], space = bytes[13], residual = bytes[14], layout = bytes[15];
  if (space >= kActionSpaceCount) return {BlobStatus::kSpace, space};
  if (layout != kObservationLayout) return {BlobStatus::kLayout, layout};
  if (layers == 0 || layers > kMaxPolicyLayers) return {BlobStatus::kLayers, layers};
  ActionMapping& m = out.mapping;
  m.space = static_cast<ActionSpace>(space);
  m.residual = residual != 0;
  m.period_ticks = blob_get<std::uint16_t>(bytes, 16);
  double* fields[] = {&m.mu_nominal, &m.mu_span, &m.mu_max, &m.theta_nominal_rad, &m.theta_span_rad, &m.theta_max_rad, &m.smoothing};
  for (std::size_t i = 0; i < 7; ++i) *fields[i] = static_cast<double>(blob_get<float>(bytes, 20 + 4 * i));
  std::size_t at = kPolicyBlobHeaderBytes;
  if (end - at < layers * kPolicyBlobLayerHeaderBytes) return {BlobStatus::kShort};
  NetView<std::int16_t>& net = out.net;
  net.layers = layers;
  for (std::size_t l = 0; l < layers; ++l, at += kPolicyBlobLayerHeaderBytes) {
    LayerView<std::int16_t>& v = net.layer[l];
    v.rows = blob_get<std::uint16_t>(bytes, at);
    v.cols = blob_get<std::uint16_t>(bytes, at + 2);
    v.stride = blob_get<std::uint16_t>(bytes, at + 4);
    if (v.rows == 0 || v.rows > kMaxPolicyWidth || v.stride > kMaxPolicyWidth || v.cols > v.stride) {
      f.status = BlobStatus::kLayerShape;
      f.layer = static_cast<std::uint32_t>(l + 1);
      f.rows = v.rows;
      f.cols = v.cols;
      f.stride = v.stride;
      return f;
    }
  }
  // Each array in place; a section must fit in what is left.
  const auto section = [&](std::size_t bytes_wanted, const void*& where) {
    if (end - at < bytes_wanted) return false;
    where = bytes + at;
    at = detail::round4(at + bytes_wanted) < end ? detail::round4(at + bytes_wanted) : end;
    return true;
  };
  for (std::size_t l = 0; l < layers; ++l) {
    LayerView<std::int16_t>& v = net.layer[l];
    const void* p = nullptr;
    if (!section(v.rows * sizeof(std::int32_t), p)) return {BlobStatus::kShort};
    v.bias = static_cast<const std::int32_t*>(p);
    if (l + 1 < layers) {
      if (!section(v.rows * sizeof(std::int8_t), p)) return {BlobStatus::kShort};
      v.shift = static_cast<const std::int8_t*>(p);
      v.out_scale = nullptr;
    } else {
      if (!section(v.rows * sizeof(float), p)) return {BlobStatus::kShort};
      v.out_scale = static_cast<const float*>(p);
      v.shift = nullptr;
    }
    if (!section(q15_weight_count(v.rows, v.stride) * sizeof(std::int16_t), p)) return {BlobStatus::kShort};
    v.weights = static_cast<const std::int16_t*>(p);
  }
  if (at != end) {
    f.status = BlobStatus::kSize;
    f.value = static_cast<std::uint32_t>(size);
    f.expected = at + 4;
    return f;
  }
  return f;
}

}  // namespace boogie::core
