// Feeds: exported policy blobs (`boogie export`'s policy.bqn) to fw::decode_policy_blob, as given
// and with their CRC-32 made right; an accepted blob runs one int16 inference and re-encodes.
// Finding: a crash or sanitizer report; an action outside [−1, 1]; a blob that does not re-encode.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "boogie/core/policy_net.hpp"
#include "boogie/fw/policy_blob.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace boogie;

void try_blob(const std::vector<std::uint8_t>& bytes, const std::uint8_t* obs_bytes, std::size_t n_obs_bytes) {
  fw::QuantisedPolicy p;
  if (fuzz::refused([&] { p = fw::decode_policy_blob(bytes, "fuzz.bqn"); })) return;
  core::PolicyNet<std::int16_t> net(p.view());
  std::array<float, core::kMaxPolicyWidth> obs{};
  for (std::size_t i = 0; i < net.net().inputs(); ++i) {
    obs[i] = i < n_obs_bytes ? static_cast<float>(static_cast<std::int8_t>(obs_bytes[i])) / 127.0f : 0.5f;
    if (obs[i] < -1.0f) obs[i] = -1.0f;
  }
  const auto& a = net.infer(obs.data());
  for (std::size_t i = 0; i < net.net().outputs(); ++i) {
    if (!(a[i] >= -1.0f && a[i] <= 1.0f)) fuzz::finding("an accepted policy acts outside [-1, 1]");
  }
  const std::vector<std::uint8_t> again = fw::encode_policy_blob(p);
  const std::vector<std::uint8_t> third = fw::encode_policy_blob(fw::decode_policy_blob(again, "re-encoded"));
  if (again != third) fuzz::finding("an accepted policy does not re-encode to the same blob");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> blob(data, data + size);
  try_blob(blob, data, size);
  fuzz::fix_crc32(blob.data(), blob.size());  // in place: one copy of an input of up to 20 kB, not three
  try_blob(blob, data + (size > 64 ? 64 : 0), size > 64 ? size - 64 : 0);
  return 0;
}
