// One bus's fault injection (faults.hpp), frame by frame: what the lock-step virtual bus applies
// to every frame that leaves its wire, and what the proxy node (proxy.hpp) applies to every frame
// it carries between two segments. The injector decides; its owner delivers through a FaultSink.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "boogie/bus/faults.hpp"
#include "boogie/bus/topology.hpp"
#include "virtual_wire.hpp"

namespace boogie::bus {

/// Where the injector's verdicts go. `from` is the owner's tag of the sender (the frame goes to
/// every node but that one; −1: every node).
class FaultSink {
 public:
  virtual ~FaultSink() = default;
  /// `w` reaches the nodes (its flags may say late; its t_ns is when).
  virtual void deliver(const WireFrame& w, int from) = 0;
  /// The notice that `w` is not coming (a WireFrame of its id, no data, kWireWithheld).
  virtual void withhold(const WireFrame& notice, int from) = 0;
};

class FaultInjector {
 public:
  /// Injects `plan` on bus `bus_index` (of `spec`'s kind and bit rates) whose time master ticks
  /// every `tick_period_ns`.
  FaultInjector(const FaultPlan& plan, std::size_t bus_index, const BusSpec& spec, std::uint64_t tick_period_ns);

  /// The frame `w` from `from` was on the wire over [start_ns, end_ns] of the bus's clock.
  /// `next_follows`: another frame is certain to come after it (only then may a reorder hold
  /// it back behind that one). Everything it decides goes to `sink`, in order.
  void pass(const WireFrame& w, int from, std::uint64_t start_ns, std::uint64_t end_ns, bool next_follows, FaultSink& sink);

  /// What it did so far (each count is made before the sink hears of it).
  FaultCounters counters() const;

 private:
  /// Decides `w`: true if a reorder holds it back.
  bool decide(WireFrame w, int from, std::uint64_t start_ns, std::uint64_t end_ns, bool next_follows, FaultSink& sink);
  void count(std::uint64_t FaultCounters::*field, std::uint64_t n = 1);
  void withhold(const WireFrame& w, int from, std::uint64_t t_ns, FaultSink& sink);

  /// A frame a fault delayed past its tick, and when it is due.
  struct Delayed {
    WireFrame w;
    int from;
    std::uint64_t due_ns;
  };

  FaultPlan plan_;
  std::size_t bus_;
  BusSpec spec_;
  std::uint64_t tick_period_ns_;
  std::int64_t tick_ = -1;                             // of the last SYNC the bus carried (-1: none yet)
  std::map<std::uint16_t, std::uint32_t> occurrence_;  // frames of each id since that SYNC
  std::uint32_t burst_left_ = 0;                       // frames a burst still loses
  std::optional<std::pair<WireFrame, int>> held_;      // reordered: delivered after the next frame
  std::vector<Delayed> delayed_;                       // late: delivered after the SYNC of the tick they are due in
  mutable std::mutex counters_mutex_;                  // others read the counters while it runs
  FaultCounters counters_;
};

}  // namespace boogie::bus
