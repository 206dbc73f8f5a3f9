// Telemetry's publishers: messages of the boogie_lcm types (telemetry/lcm/*.lcm) on the channels
// below, each stamped with the run's simulated time. The default is an LCM log file, which
// lcm-logplayer and lcm-spy read, written to a temporary beside the target and renamed at the
// end, so a run that fails midway leaves no half-written log; live UDP multicast is an option,
// on the host only.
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
extern "C" {
struct _lcm_t;  // LCM's C handle (lcm/lcm.h)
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
inline constexpr const char* kHostChannel = "BOOGIE_HOST";          ///< boogie_lcm::host_command_t (commanded walks, 100 Hz)
inline constexpr const char* kWorldChannel = "BOOGIE_WORLD";        ///< boogie_lcm::world_t (once, at the start)

/// Where telemetry goes: an LCM log file (the default) or a live LCM stream.
class Publisher {
 public:
  virtual ~Publisher() = default;
  Publisher() = default;
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  /// Sends `msg` (any lcm-gen type) on `channel`, stamped with simulated time `utime` [µs].
  template <class Msg>
  void publish(const std::string& channel, const Msg& msg, std::int64_t utime) {
    buffer_.resize(static_cast<std::size_t>(msg.getEncodedSize()));
    if (msg.encode(buffer_.data(), 0, static_cast<int>(buffer_.size())) < 0) {
      throw std::runtime_error("cannot encode an LCM message for " + channel);
    }
    write(channel, utime);
    ++events_;
  }

  /// The end of the run: a log is closed and renamed into place; a live stream has nothing to do.
  virtual void commit() {}
  std::uint64_t events() const { return events_; }

 protected:
  /// Sends buffer_ (the encoded message).
  virtual void write(const std::string& channel, std::int64_t utime) = 0;
  std::vector<std::uint8_t> buffer_;

 private:
  std::uint64_t events_ = 0;
};

/// An LCM log file, written to a temporary beside the target and renamed by commit().
class LcmLogWriter final : public Publisher {
 public:
  /// Opens `path`'s temporary (std::runtime_error naming the file if it cannot).
  explicit LcmLogWriter(std::filesystem::path path);
  ~LcmLogWriter() override;  ///< without commit(): the temporary is removed

  void commit() override;

 private:
  void write(const std::string& channel, std::int64_t utime) override;

  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::unique_ptr<lcm::LogFile> log_;
};

/// Why `url` may not carry live telemetry, or empty if it may: only udpm:// with ttl=0, whose
/// datagrams never leave the host (the house's loopback rule; LCM's own default is ttl=0 too,
/// but a URL must say so, so that nobody sends to the network by a typo).
std::string live_url_problem(const std::string& url);

/// Live telemetry: LCM's UDP multicast, messages sent as they are made.
class LcmLive final : public Publisher {
 public:
  /// std::runtime_error for a URL that live_url_problem() refuses or LCM cannot open.
  explicit LcmLive(const std::string& url);
  ~LcmLive() override;

 private:
  void write(const std::string& channel, std::int64_t utime) override;

  std::string url_;
  ::_lcm_t* lcm_ = nullptr;
};

}  // namespace boogie::telemetry
