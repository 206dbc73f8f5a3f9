// Feeds: LCM logs (telemetry.lcmlog, via a file in /tmp) to `boogie log` (lcm_log_tables), `boogie
// plot` (read_plot_log) and `boogie view` (read_run_samples, make_replay, to_json).
// Finding: a crash, sanitizer report, out-of-memory or hang; an exception but runtime_error.

// LCM's own reader (liblcm, not instrumented) callocs an event's stated data length before it
// reads it: 30 bytes of input may ask for 2 GiB, which it frees when the read comes up short.
// That costs the fuzzer 25 ms an input and finds nothing of ours, so the target caps every
// stated length at the input's size: truncated events, and LCM's handling of them, remain.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "log_command.hpp"
#include "plot_command.hpp"
#include "replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace boogie;
  static fuzz::TempFile file(".lcmlog");
  std::vector<std::uint8_t> log(data, data + size);
  const std::uint8_t sync[4] = {0xED, 0xA1, 0xDA, 0x01};
  for (std::size_t i = 0; i + 28 <= log.size(); ++i) {  // wherever LCM may find an event header
    if (std::memcmp(&log[i], sync, 4) != 0) continue;
    std::uint8_t* len = &log[i + 24];  // sync, event number, utime, channel length, data length
    const std::uint32_t stated = (std::uint32_t{len[0]} << 24) | (std::uint32_t{len[1]} << 16) | (std::uint32_t{len[2]} << 8) | len[3];
    if (stated > size) {
      const auto capped = static_cast<std::uint32_t>(size);
      len[0] = static_cast<std::uint8_t>(capped >> 24);
      len[1] = static_cast<std::uint8_t>(capped >> 16);
      len[2] = static_cast<std::uint8_t>(capped >> 8);
      len[3] = static_cast<std::uint8_t>(capped);
    }
  }
  const std::string& path = file.write(log.data(), log.size());
  std::size_t unknown = 0;
  (void)fuzz::refused([&] { (void)cli::lcm_log_tables(path, unknown); });
  (void)fuzz::refused([&] { (void)cli::read_plot_log(path); });
  (void)fuzz::refused([&] {
    const std::vector<cli::RunSample> samples = cli::read_run_samples(path);
    (void)cli::to_json(cli::make_replay(samples)).dump();
  });
  return 0;
}
