// Feeds: training checkpoints (`boogie train`'s checkpoint.bin) to train::Trainer::resume_from_bytes,
// with their CRC-32 made right (a wrong one is refused first; fuzz_policy_file covers that check).
// Finding: a crash, sanitizer report, out-of-memory or hang; an exception other than runtime_error.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "boogie/train/trainer.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace boogie;
  std::unique_ptr<train::Trainer> t;
  if (fuzz::refused([&] { t = train::Trainer::resume_from_bytes(fuzz::with_crc32(data, size), "fuzz/checkpoint.bin"); })) return 0;
  (void)t->episodes_done();
  (void)t->policy();
  return 0;
}
