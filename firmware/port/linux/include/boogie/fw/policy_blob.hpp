// The exported policy as the Linux port loads it: the quantised network (core::PolicyNet<int16>)
// and its action mapping, in a versioned blob that `boogie export` writes.
//
// Layout, little-endian, every section starting on a 4-byte boundary:
//   u8[8]  magic "BOOGIEQN"
//   u32    version (kPolicyBlobVersion)
//   u8     layers L (1..core::kMaxPolicyLayers), u8 action space (core::ActionSpace),
//   u8     residual (0/1), u8 observation layout (kObservationLayout)
//   u16    period_ticks, u16 reserved (0)
//   f32 ×7 μ nominal, μ span, μ max, θ nominal, θ span, θ max [rad], smoothing
//   per layer: u16 rows, u16 cols, u16 stride, u16 reserved (0)
//   per layer: i32 bias[rows]; hidden: i8 shift[rows]; output: f32 out_scale[rows];
//              i16 weights[core::q15_weight_count(rows, stride)], in the int16 kernel's
//              blocks of rows (core::q15_weight_index; each section zero-padded to 4 bytes)
//   u32    CRC-32 (zlib) of every byte before it
// The loader rejects a wrong magic, version, size or CRC, and a network that does not fit the
// firmware's buffers, its observation and actions, or the no-overflow bound, with a one-line
// message.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "boogie/core/policy_net.hpp"
#include "boogie/core/policy_io.hpp"

namespace boogie::fw {

inline constexpr char kPolicyBlobMagic[9] = "BOOGIEQN";
/// 2: the weights in blocks of rows (version 1 had them row by row).
inline constexpr std::uint32_t kPolicyBlobVersion = 2;
/// The observation the network takes: 1 = core::observe's.
inline constexpr std::uint8_t kObservationLayout = 1;

/// A quantised network that owns its arrays.
struct QuantisedLayer {
  std::uint16_t rows = 0, cols = 0, stride = 0;
  std::vector<std::int16_t> weights;  ///< core::q15_weight_index's layout, padding zero
  std::vector<std::int32_t> bias;
  std::vector<std::int8_t> shift;     ///< hidden layers
  std::vector<float> out_scale;       ///< the output layer
};

struct QuantisedPolicy {
  core::ActionMapping mapping{};
  std::vector<QuantisedLayer> layers;

  /// Views into this object's arrays (valid while it lives and is not changed).
  core::NetView<std::int16_t> view() const;
  /// Empty if the network can run in the firmware; else what is wrong, in a few words.
  std::string check() const;
};

/// The blob's bytes.
std::vector<std::uint8_t> encode_policy_blob(const QuantisedPolicy& p);
/// Parses and checks a blob; throws std::runtime_error("<what>: <fault>").
QuantisedPolicy decode_policy_blob(const std::vector<std::uint8_t>& bytes, const std::string& what);
/// Reads and decodes a blob file.
QuantisedPolicy load_policy_blob(const std::filesystem::path& path);

}  // namespace boogie::fw
