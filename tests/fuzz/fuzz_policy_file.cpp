// Feeds: trained policy files (`boogie train`'s policy.bin) to train::parse_policy, as given and
// with their CRC-32 made right; an accepted policy acts once on a zero observation.
// Finding: a crash, sanitizer report, out-of-memory or hang; an exception other than runtime_error.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "boogie/train/policy.hpp"
#include "fuzz_support.hpp"

namespace {

void try_policy(std::string bytes) {
  using namespace boogie;
  train::Policy p;
  if (fuzz::refused([&] { p = train::parse_policy(std::move(bytes), "fuzz.bin"); })) return;
  const std::vector<double> a = p.act(std::vector<double>(p.observation_size(), 0.0));
  if (a.size() != p.action_size()) fuzz::finding("an accepted policy gives the wrong number of actions");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try_policy(std::string(reinterpret_cast<const char*>(data), size));
  try_policy(boogie::fuzz::with_crc32(data, size));
  return 0;
}
