// A CAN bus in userspace, for machines whose kernel has no CAN (this one: CONFIG_CAN unset).
//
// One process serves the buses (a thread of the simulator, normally); nodes in any process on the
// host connect to it over a Unix domain socket (abstract name "boogie-can-NAME", SOCK_SEQPACKET)
// with `open_port("virtual:NAME")`. The server models the wire: one frame at a time, each
// occupying the bus for its worst-case transmission time (timing.hpp) at the bus's bit rates;
// when the bus frees, the lowest id among the waiting frames wins, as in arbitration; a frame is
// delivered to every other node when its transmission ends. It measures the load.
//
// Two clocks: in real time, frames start no earlier than they were sent and are delivered at
// their end on the monotonic clock (the server waits for it); in lock-step ("virtual time"), the
// bus's clock advances only by transmissions and frames are delivered as soon as the server has
// them, so a lock-step loop runs as fast as the machine allows.
#pragma once

#include <cstdint>
#include <ctime>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "boogie/bus/faults.hpp"
#include "boogie/bus/topology.hpp"

namespace boogie::bus {

struct WireFrame;  // virtual_wire.hpp: the message between a node and the server

struct VirtualBusStats {
  std::uint64_t frames = 0;
  std::uint64_t busy_ns = 0;          ///< bus time spent transmitting
  std::uint64_t first_start_ns = 0;   ///< start of the first transmission
  std::uint64_t last_end_ns = 0;      ///< end of the last one
  std::map<std::uint16_t, std::uint64_t> frames_by_id;
  std::uint64_t queued = 0;           ///< frames waiting for the wire or on it now
  /// Frames whose wire time is over and whose verdict has been handed to the nodes (delivered,
  /// withheld, or held back for the next frame): once `settled` reaches what was sent, every
  /// node can read all of it with a receive that does not wait.
  std::uint64_t settled = 0;
  /// Counts a frame of `id` that was on the wire over [start_ns, end_ns].
  void add(std::uint16_t id, std::uint64_t start_ns, std::uint64_t end_ns) {
    if (frames == 0) first_start_ns = start_ns;
    ++frames;
    busy_ns += end_ns - start_ns;
    last_end_ns = end_ns;
    ++frames_by_id[id];
  }
  /// Busy fraction over [first start, last end]; 0 before two frames.
  double load() const {
    return last_end_ns > first_start_ns ? static_cast<double>(busy_ns) / static_cast<double>(last_end_ns - first_start_ns) : 0.0;
  }
};

enum class BusClock : std::uint8_t { kRealTime, kVirtual };
enum class Serving : std::uint8_t { kOwnThread, kCaller };

class VirtualBusServer {
 public:
  /// Starts serving bus `name` with the kind and bit rates of `spec` (its name is not used).
  /// In virtual time a SYNC frame for tick k starts no earlier than k · `tick_period_ns`, so the
  /// bus's clock follows the plant's ticks (0: it follows the transmissions alone).
  /// Throws std::runtime_error if the name is taken (another server) or the socket fails.
  VirtualBusServer(const std::string& name, const BusSpec& spec, BusClock clock, std::uint64_t tick_period_ns = 0);
  /// Serves several buses from one thread: bus i is `names[i]` with `specs[i]`. Each has its own
  /// wire and clock; one thread waking for all of them costs fewer context switches than a
  /// thread per bus (they are expensive on this machine, see ARCHITECTURE.md).
  /// `faults` (faults.hpp) are injected into every bus; they need the virtual clock and a tick
  /// period (std::invalid_argument otherwise).
  /// `serving`: a thread of its own serves the buses, or (kCaller) the owner's thread does, in
  /// pump(): a lock-stepped plant that waits for its answers anyway serves the buses meanwhile,
  /// and a tick's frames then cross no thread of this process (virtual time only).
  VirtualBusServer(const std::vector<std::string>& names, const std::vector<BusSpec>& specs, BusClock clock,
                   std::uint64_t tick_period_ns = 0, const FaultPlan& faults = {}, Serving serving = Serving::kOwnThread);
  ~VirtualBusServer();
  VirtualBusServer(const VirtualBusServer&) = delete;
  VirtualBusServer& operator=(const VirtualBusServer&) = delete;

  std::size_t size() const { return buses_.size(); }
  /// Serving::kCaller: one pass — what waits on the wires, then up to `timeout_ms` for the nodes'
  /// frames and what they bring. std::logic_error on a server with its own thread.
  void pump(int timeout_ms);
  bool has_own_thread() const { return thread_.joinable(); }
  VirtualBusStats stats(std::size_t bus = 0) const;
  /// What the fault injection did on bus `bus`.
  FaultCounters fault_counters(std::size_t bus = 0) const;
  const std::string& name(std::size_t bus = 0) const;

  /// From now on every frame bus `bus` carries is also written to `path` in candump log format
  /// ("(seconds.micro) iface id#data", "id##1data" for FD), through `path`.tmp.
  void log_to(std::size_t bus, const std::string& path, const std::string& iface);
  /// Stops logging bus `bus` and renames its log into place; returns the frames written.
  std::uint64_t close_log(std::size_t bus);

 private:
  struct Bus;
  struct Connection;
  struct Io;
  struct Sink;  // a bus's fault injector delivers through it
  void serve();
  /// The wires' pass and the flush; returns when the first frame on a wire ends (real time).
  std::uint64_t run_wires();
  /// Waits (up to `wait`; null: until something comes) and reads new nodes and frames; false
  /// once the server is stopping.
  bool wait_and_read(const timespec* wait);
  /// The frame on the wire has ended: to every other node, through the faults if there are any.
  void finish_frame(Bus& b);
  /// Hands each connection what the wires delivered to it since the last flush, in one message.
  void flush();
  void start_frame(Bus& b) const;
  void deliver(Bus& b, const WireFrame& w, int from);
  /// Accepts every node waiting on `listen_fd`: bus `bus`'s, or (null) the group socket's.
  void accept_all(int listen_fd, Bus* bus);
  /// A frame `c` sent, onto its bus's queue.
  void take(Connection& c, const WireFrame& w, std::uint64_t seq);
  /// Closes a connection that is gone.
  void drop(Connection* c);
  void close_all();

  BusClock clock_;
  std::uint64_t tick_period_ns_;
  int wake_fd_[2] = {-1, -1};  // self-pipe to stop the thread
  mutable std::mutex stats_mutex_;  // guards every bus's stats and log
  std::vector<std::unique_ptr<Bus>> buses_;
  int group_listen_fd_ = -1;  // the group socket (several buses), for nodes on all of them
  std::vector<std::unique_ptr<Connection>> connections_;
  std::unique_ptr<Io> io_;
  std::thread thread_;
};

/// The abstract socket name of virtual bus `name` ("boogie-can-NAME").
std::string virtual_bus_address(const std::string& name);

}  // namespace boogie::bus
