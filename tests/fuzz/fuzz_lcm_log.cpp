// Feeds: LCM logs (telemetry.lcmlog) to `boogie log` (lcm_log_tables), `boogie plot`
// (read_plot_log) and `boogie view` (read_run_samples, make_replay, to_json), through their
// from-memory entries, which the path readers call with the file's bytes; the events are read by
// telemetry::LcmLogReader (LCM's format, LCM's reading, every length checked before it is used).
// Finding: a crash, sanitizer report, out-of-memory or hang; an exception but runtime_error.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "log_command.hpp"
#include "plot_command.hpp"
#include "replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace boogie;
  const std::string_view log(reinterpret_cast<const char*>(data), size);
  std::size_t unknown = 0;
  (void)fuzz::refused([&] { (void)cli::lcm_log_tables_from_bytes(log, "fuzz.lcmlog", unknown); });
  (void)fuzz::refused([&] { (void)cli::read_plot_log_from_bytes(log, "fuzz.lcmlog"); });
  (void)fuzz::refused([&] {
    const std::vector<cli::RunSample> samples = cli::read_run_samples_from_bytes(log, "fuzz.lcmlog");
    (void)cli::to_json(cli::make_replay(samples)).dump();
  });
  return 0;
}
