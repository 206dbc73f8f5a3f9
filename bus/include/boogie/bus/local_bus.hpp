// CAN buses inside one process and one thread: every frame a node sends is in every other node's
// inbox on that bus as send() returns, in the order sent. No server, no sockets, no threads: a
// lock-stepped walk that drives the firmware's node itself (LinuxFirmware::poll) runs its whole
// loop — frames encoded, E2E-protected, decoded by every node — without one system call.
//
// The wire is modelled for the figures, not the order: the bus's clock advances by each frame's
// worst-case time (timing.hpp) and catches up with the time master's tick at each SYNC, as the
// lock-step virtual bus's does, and it counts frames, busy time and frames by id. Frames are not
// arbitrated (a lock-stepped node waits for its tick's frames, whatever their order).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "boogie/bus/port.hpp"
#include "boogie/bus/topology.hpp"
#include "boogie/bus/virtual_bus.hpp"

namespace boogie::bus {

class LocalBus {
 public:
  /// Buses of `specs`' kinds and bit rates; the time master ticks every `tick_period_ns`.
  LocalBus(const std::vector<BusSpec>& specs, std::uint64_t tick_period_ns);
  ~LocalBus();
  LocalBus(const LocalBus&) = delete;
  LocalBus& operator=(const LocalBus&) = delete;

  /// A new node's port on bus `bus` (classic or FD as the bus is). The port must not outlive the bus.
  std::unique_ptr<Port> attach(std::size_t bus);
  std::size_t size() const { return buses_.size(); }
  /// Frames, busy time and frames by id of bus `bus` (queued is always 0).
  const VirtualBusStats& stats(std::size_t bus) const;
  /// From now on bus `bus`'s frames are also written to the candump log `path`.
  void log_to(std::size_t bus, const std::string& path, const std::string& iface);
  /// Stops logging bus `bus` and renames its log into place; returns the frames written.
  std::uint64_t close_log(std::size_t bus);

 private:
  struct Bus;
  class LocalPort;
  std::uint64_t tick_period_ns_;
  std::vector<std::unique_ptr<Bus>> buses_;
};

}  // namespace boogie::bus
