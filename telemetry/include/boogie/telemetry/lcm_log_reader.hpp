// Reading an LCM log (a run's telemetry.lcmlog) from its bytes in memory. LCM's own C++ reader,
// lcm::LogFile, opens paths only, and its C reader callocs an event's stated data length before
// reading it (a 30-byte file may ask for 2 GiB). This one reads the same format the same way —
// LCM 1.3's lcm_eventlog_read_next_event (lcm/eventlog.c): each event is the sync word
// 0xEDA1DA01, a big-endian int64 event number, int64 timestamp, int32 channel length, int32 data
// length, the channel and the data. As LCM's, the reader skips bytes up to the first sync word,
// and ends at a header, channel or data cut short, at a channel length outside [1, 999] or a
// negative data length, and at an event followed by four bytes that are not the next sync word
// (dropping that event) — checking every length against the bytes there are before using it.
// The path readers (`boogie log`, `boogie plot`, `boogie view`) and their fuzz target
// (tests/fuzz/fuzz_lcm_log) both go through it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace boogie::telemetry {

/// One event of a log; `data` points into the log's bytes (valid while they are).
struct LcmLogEvent {
  std::int64_t eventnum = 0;
  std::int64_t timestamp = 0;  ///< [µs]
  std::string channel;
  const void* data = nullptr;
  std::int32_t datalen = 0;
};

class LcmLogReader {
 public:
  /// Reads `bytes` (not copied: they must outlive the reader and its events).
  explicit LcmLogReader(std::string_view bytes) : bytes_(bytes) {}
  /// The next event, or nullptr at the log's end (or where LCM's reader would stop). Valid until
  /// the next call.
  const LcmLogEvent* next();

 private:
  const LcmLogEvent* end();
  std::string_view bytes_;
  std::size_t at_ = 0;
  LcmLogEvent event_;
};

/// The whole file `path`; std::runtime_error "cannot read the LCM log 'PATH'" if it cannot be
/// opened (where lcm::LogFile's good() is false).
std::string read_log_file(const std::filesystem::path& path);

}  // namespace boogie::telemetry
