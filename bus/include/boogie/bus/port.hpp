// One node's attachment to one CAN bus, whatever carries it: kernel SocketCAN (`socketcan:IF`)
// or the userspace virtual bus (`virtual:NAME`). The firmware's Linux port and the simulator's
// nodes use only this interface.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "boogie/bus/topology.hpp"
#include "boogie/common/can/frame.hpp"

namespace boogie::bus {

/// A received frame and when the bus delivered it [ns, CLOCK_MONOTONIC for SocketCAN and the
/// real-time virtual bus; the bus's own clock for a virtual bus in lock-step].
struct Received {
  can::Frame frame;
  std::uint64_t t_ns = 0;
  /// A withheld notice from a lock-step virtual bus that injects faults (faults.hpp): the frame
  /// of `frame.id` due now is not coming. It carries no data (len 0) and is no frame: a node's
  /// protocol logic must ignore it; only the lock-step wait for a tick's frames reads it.
  bool withheld = false;
  /// From the same bus: this frame arrives past the deadline of the tick it lands in (a fault
  /// delayed it). A lock-stepped node reads it after that tick, as a real node would have
  /// computed before it came.
  bool late = false;
};

/// The extended id a marked frame travels under on SocketCAN (Port::forward).
inline constexpr std::uint32_t kMarkedIdBase = 0x1B0C0000;

class Port {
 public:
  virtual ~Port() = default;
  /// Queues a frame for transmission; throws std::runtime_error if the bus is gone.
  virtual void send(const can::Frame& f) = 0;
  /// Queues `n` frames at once, in order (one system call where the backend allows: a tick's
  /// burst then wakes the bus once, not once per frame).
  virtual void send(const can::Frame* frames, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) send(frames[i]);
  }
  /// Sends `r.frame` with the marks of a lock-step fault injector (Received::withheld, late), as
  /// the proxy node (proxy.hpp) passes frames on; a frame without marks goes as send() sends it.
  /// SocketCAN carries a marked frame under an extended id, kMarkedIdBase | withheld · 0x800 |
  /// late · 0x1000 | id (no node of the protocol sends extended ids), and receive() reads the
  /// marks back; the virtual bus carries them in its own message.
  virtual void forward(const Received& r) = 0;
  /// Sends what waits: a port that shares its connection with other buses' (a virtual bus's
  /// group connection) holds what it is given until then, so that a tick's frames for every bus
  /// go in one message. receive() and wait_any() flush first; a node flushes each tick's end.
  virtual void flush() {}
  /// Waits up to `timeout_ms` (0: just look, −1: forever) for a frame; false if none came.
  virtual bool receive(Received& r, int timeout_ms) = 0;
  /// A descriptor that becomes readable when a frame is waiting (for poll over several buses).
  virtual int fd() const = 0;
  /// Frames already taken off the descriptor wait here (a virtual bus's message holds several):
  /// receive() has them though fd() is not readable.
  virtual bool holds_frames() const { return false; }
  virtual std::string name() const = 0;
};

/// What receive() throws when the bus itself has gone (the virtual bus's server ended): for a
/// node, the end of the run rather than a fault.
class BusClosed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What open_port() throws when the URL is well formed but no such bus exists (yet).
class NoSuchBus : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Opens `url`: "socketcan:IFACE" or "virtual:NAME" (a virtual bus some process serves, see
/// virtual_bus.hpp). `fd_frames`: the node sends every frame as CAN FD (with bit-rate switch)
/// and accepts both kinds; otherwise it sends and accepts classic frames. Throws
/// std::runtime_error with a one-line message naming the problem (a malformed URL, a kernel
/// without CAN, a missing interface, no such virtual bus).
std::unique_ptr<Port> open_port(const std::string& url, bool fd_frames);

/// The URLs of a topology's buses from one --can URL: "virtual:NAME" gives NAME-<bus name>;
/// "socketcan:vcan0" gives vcan0, vcan1, ... (a single bus takes the URL as it is). Throws
/// std::runtime_error if several buses would need an interface name ending in a number.
std::vector<std::string> bus_urls(const std::string& url, const Topology& t);

/// Opens a port on each of `urls` (FD or classic as the topology's bus is). A virtual bus that
/// is not served yet is retried for up to `wait_s` (its simulator may be starting).
std::vector<std::unique_ptr<Port>> open_ports(const std::vector<std::string>& urls, const Topology& t, double wait_s = 0.0);

/// Waits up to `timeout_ms` until a frame is readable on any of `ports`; false on timeout.
bool wait_any(const std::vector<std::unique_ptr<Port>>& ports, int timeout_ms);

/// The default URL: SocketCAN vcan0 where it exists, else the virtual bus "boogie".
std::string default_can_url();

/// CLOCK_MONOTONIC [ns]: the clock of every real-time stamp above.
std::uint64_t monotonic_ns();

/// One candump log line: "(seconds.micro) iface id#data", and "id##1data" for CAN FD (with
/// bit-rate switch); newline-terminated.
std::string candump_line(const can::Frame& f, std::uint64_t t_ns, const std::string& iface);
/// The same line written to `out`, which holds kMaxCandumpLineHead + iface.size() + 128 bytes;
/// returns its length (no terminating NUL).
inline constexpr std::size_t kMaxCandumpLineHead = 48;
std::size_t format_candump_line(char* out, const can::Frame& f, std::uint64_t t_ns, std::string_view iface);

}  // namespace boogie::bus
