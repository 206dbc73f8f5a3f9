// An LCM log file being written: messages of the boogie_lcm types (telemetry/lcm/*.lcm) on the
// channels below, each event stamped with the run's simulated time. lcm-logplayer and lcm-spy
// read it. Written to a temporary beside the target and renamed by commit(), so a run that
// fails midway leaves no half-written log.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace lcm {
class LogFile;
}

namespace boogie::telemetry {

/// The channels, one per message type.
inline constexpr const char* kTrunkChannel = "BOOGIE_TRUNK";        ///< boogie_lcm::trunk_state_t
inline constexpr const char* kJointsChannel = "BOOGIE_JOINTS";      ///< boogie_lcm::joint_states_t
inline constexpr const char* kCommandsChannel = "BOOGIE_COMMANDS";  ///< boogie_lcm::commands_t
inline constexpr const char* kCpgChannel = "BOOGIE_CPG";            ///< boogie_lcm::cpg_state_t
inline constexpr const char* kPolicyChannel = "BOOGIE_POLICY";      ///< boogie_lcm::policy_action_t
inline constexpr const char* kRewardChannel = "BOOGIE_REWARD";      ///< boogie_lcm::reward_terms_t
inline constexpr const char* kBusChannel = "BOOGIE_BUS";            ///< boogie_lcm::bus_stats_t

class LcmLogWriter {
 public:
  /// Opens `path`'s temporary (std::runtime_error naming the file if it cannot).
  explicit LcmLogWriter(std::filesystem::path path);
  ~LcmLogWriter();  ///< without commit(): the temporary is removed
  LcmLogWriter(const LcmLogWriter&) = delete;
  LcmLogWriter& operator=(const LcmLogWriter&) = delete;

  /// Appends `msg` (any lcm-gen type) on `channel` at simulated time `utime` [µs].
  template <class Msg>
  void publish(const std::string& channel, const Msg& msg, std::int64_t utime) {
    buffer_.resize(static_cast<std::size_t>(msg.getEncodedSize()));
    if (msg.encode(buffer_.data(), 0, static_cast<int>(buffer_.size())) < 0) {
      throw std::runtime_error("cannot encode an LCM message for " + channel);
    }
    write(channel, utime);
  }

  /// Closes the log and renames it to its path.
  void commit();
  std::uint64_t events() const { return events_; }

 private:
  void write(const std::string& channel, std::int64_t utime);

  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::unique_ptr<lcm::LogFile> log_;
  std::vector<std::uint8_t> buffer_;
  std::uint64_t events_ = 0;
};

}  // namespace boogie::telemetry
