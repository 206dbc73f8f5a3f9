// Feeds: candump log text (a run's can0.log) to the reader of `boogie log` (cli::candump_rows).
// Finding: a crash, sanitizer report or hang; an exception other than the reader's runtime_error;
// a row count that is not the count of frames.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_support.hpp"
#include "log_command.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace boogie;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::size_t frames = 0;
  std::string rows;
  if (fuzz::refused([&] { rows = cli::candump_rows(in, "fuzz.log", frames); })) return 0;
  std::size_t lines = 0;
  for (char c : rows) lines += c == '\n' ? 1U : 0U;
  if (lines != frames) fuzz::finding("the CSV has another number of rows than frames");
  return 0;
}
