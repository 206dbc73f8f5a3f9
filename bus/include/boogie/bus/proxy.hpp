// The proxy node: a gateway between two segments of each bus — the firmware's and the plant's —
// that carries every frame across and injects a fault plan (faults.hpp) into what it carries.
// It runs on any Port, so the same faults reach the firmware over kernel SocketCAN (vcan) as on
// the lock-step virtual bus, where the server injects them itself.
//
// Lock-step: the proxy replaces a frame it drops with a withheld notice and delivers a late one
// marked late (Port::forward), exactly as the faulty virtual bus does. Its decisions are the same
// hash of (seed, bus, id, tick of the last SYNC, rank among that tick's frames of the id), so a
// plan of per-frame faults (loss, corruption, duplication, delay) and windows (bus off, babble,
// servo stop) hits the same frames through the proxy as on the faulty virtual bus: the walk is
// the same to the last digit (Faults.ThroughAProxyTheWalkIsTheFaultyVirtualBusOne). Bursts and
// reordering depend on the order in which frames from both sides reach one wire, which the two
// segments do not share: they may hit other frames, alike in kind and rate.
//
// Time: the proxy keeps a model of each bus's clock — the start of the tick of the last SYNC
// (tick · period), advanced by the worst-case time of each frame it carries — for the windows
// and the delays.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "boogie/bus/faults.hpp"
#include "boogie/bus/port.hpp"
#include "boogie/bus/topology.hpp"

namespace boogie::bus {

class FaultProxy {
 public:
  enum Side : std::size_t { kFirmwareSide = 0, kPlantSide = 1 };

  /// Bridges bus i of `firmware_side` with bus i of `plant_side` (of `specs[i]`), whose time
  /// master ticks every `tick_period_ns`, injecting `plan`. Throws std::invalid_argument if the
  /// counts differ or the period is 0.
  FaultProxy(std::vector<std::unique_ptr<Port>> firmware_side, std::vector<std::unique_ptr<Port>> plant_side,
             const std::vector<BusSpec>& specs, std::uint64_t tick_period_ns, const FaultPlan& plan);
  ~FaultProxy();
  FaultProxy(const FaultProxy&) = delete;
  FaultProxy& operator=(const FaultProxy&) = delete;

  /// Carries frames until `stop` is set (looked at every 20 ms at least); throws what a port
  /// throws (BusClosed when a virtual bus ends, std::runtime_error when a send fails).
  void run(const std::atomic<bool>& stop);

  std::size_t size() const { return buses_.size(); }
  /// Frames taken from `side` of bus `bus` (each passed on, withheld or held back) so far.
  std::uint64_t taken(std::size_t bus, Side side) const;
  /// Frames put on `side`'s segment of bus `bus` (passed on, duplicated, withheld notices, a
  /// babbler's) so far: with what that segment's own nodes sent, what its wire will carry.
  std::uint64_t forwarded(std::size_t bus, Side side) const;
  /// What the faults did on bus `bus`.
  FaultCounters counters(std::size_t bus) const;

 private:
  struct Bus;
  struct Sink;
  std::vector<std::unique_ptr<Bus>> buses_;
};

}  // namespace boogie::bus
