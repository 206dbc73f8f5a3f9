// The exported policy as the Linux port loads it: the quantised network (core::PolicyNet<int16>)
// and its action mapping, in arrays of its own, read from and written to the blob whose format
// core/policy_blob.hpp defines. The loader rejects a wrong magic, version, size or CRC, and a
// network that does not fit the firmware's buffers, its observation and actions, or the
// no-overflow bound, with a one-line message.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "boogie/core/policy_blob.hpp"
#include "boogie/core/policy_io.hpp"
#include "boogie/core/policy_net.hpp"

namespace boogie::fw {

using core::kObservationLayout;
using core::kPolicyBlobMagic;
using core::kPolicyBlobVersion;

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
