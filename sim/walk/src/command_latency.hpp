// Real time: how long each tick's six commands took to reach the servos, from the tick's start
// (its SYNC and feedback sent) to the last of them delivered.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "boogie/common/can/protocol.hpp"
#include "boogie/walk/walk.hpp"

namespace boogie::walk {

class CommandLatency {
 public:
  /// Tick `tick` started at `start_ns` (CLOCK_MONOTONIC).
  void start(std::uint32_t tick, std::uint64_t start_ns) { pending_[tick & 7U] = {start_ns, 0, 0}; }

  /// A frame the servos heard at `t_ns`: a command answers the tick it names, this one or
  /// (late) an earlier one.
  void heard(const can::Frame& f, std::uint64_t t_ns) {
    can::LegCommand c;
    if (!can::decode(f, c)) return;
    Pending& answered = pending_[c.tick_mod8 & 7U];
    answered.last_ns = std::max(answered.last_ns, t_ns);
    if (++answered.commands == robot::kNumLegs && answered.last_ns > answered.start_ns) latencies_ns_.push_back(answered.last_ns - answered.start_ns);
  }

  /// The median, the 99th percentile and the largest, into `b` (none measured: left unset).
  void report(BusReport& b) const {
    if (latencies_ns_.empty()) return;
    std::vector<std::uint64_t> l = latencies_ns_;
    std::sort(l.begin(), l.end());
    const auto at = [&](double q) {
      return static_cast<double>(l[std::min(l.size() - 1, static_cast<std::size_t>(q * static_cast<double>(l.size())))]) * 1e-9;
    };
    b.latency_p50_s = at(0.50);
    b.latency_p99_s = at(0.99);
    b.latency_max_s = static_cast<double>(l.back()) * 1e-9;
  }

 private:
  struct Pending {
    std::uint64_t start_ns;  ///< when the tick's SYNC and feedback went out
    std::uint64_t last_ns;   ///< the latest of its commands' deliveries so far
    std::size_t commands;    ///< of its six commands, those delivered
  };
  std::array<Pending, 8> pending_{};  // by tick mod 8
  std::vector<std::uint64_t> latencies_ns_;
};

}  // namespace boogie::walk
