#include "boogie/bus/virtual_bus.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "boogie/bus/port.hpp"
#include "boogie/bus/timing.hpp"
#include "boogie/common/can/protocol.hpp"
#include "virtual_wire.hpp"

namespace boogie::bus {

namespace {

sockaddr_un abstract_address(const std::string& name, socklen_t& len) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  const std::string path = virtual_bus_address(name);
  if (path.size() + 1 > sizeof(a.sun_path)) throw std::runtime_error("virtual bus name '" + name + "' is too long");
  std::memcpy(a.sun_path + 1, path.data(), path.size());  // sun_path[0] = 0: the abstract namespace
  len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + path.size());
  return a;
}

struct Pending {
  WireFrame w;
  int from;
  std::uint64_t ready_ns;
  std::uint64_t seq;
};

/// A frame a fault delayed past its tick, and when it is due.
struct Delayed {
  WireFrame w;
  int from;
  std::uint64_t due_ns;
};

}  // namespace

/// One bus's wire: its nodes, the frames waiting for it, the frame on it, what it measured.
struct VirtualBusServer::Bus {
  std::string name;
  BusSpec spec;
  int listen_fd = -1;
  std::vector<int> clients;
  std::vector<Pending> pending;
  bool busy = false;  // a frame is on the wire
  Pending in_flight{};
  std::uint64_t in_flight_start = 0;
  std::uint64_t in_flight_end = 0;
  std::uint64_t free_ns = 0;  // when the wire last became free
  VirtualBusStats stats;      // guarded by stats_mutex_, as is the log
  std::FILE* log = nullptr;
  std::string log_path;
  std::string log_iface;
  std::uint64_t logged = 0;
  // Fault injection (faults.hpp): where the bus is in the time master's ticks, and what the
  // faults hold back.
  std::size_t index = 0;
  std::int64_t tick = -1;                     // of the last SYNC the bus carried (-1: none yet)
  std::map<std::uint16_t, std::uint32_t> occurrence;  // frames of each id since that SYNC
  std::uint32_t burst_left = 0;               // frames a burst still loses
  std::optional<std::pair<WireFrame, int>> held;  // reordered: delivered after the next frame
  std::vector<Delayed> delayed;               // late: delivered after the SYNC of the tick they are due in
  FaultCounters faults;                       // guarded by stats_mutex_

  std::uint64_t frame_ns(const WireFrame& w) const {
    const bool fd = (w.flags & kWireFd) != 0;
    const double s = fd ? fd_frame_s(can::fd_frame_length(w.len), spec.nominal_bps, spec.data_bps) : classic_frame_s(w.len, spec.nominal_bps);
    return static_cast<std::uint64_t>(s * 1e9 + 0.5);
  }
};

std::string virtual_bus_address(const std::string& name) { return "boogie-can-" + name; }

VirtualBusServer::VirtualBusServer(const std::string& name, const BusSpec& spec, BusClock clock, std::uint64_t tick_period_ns)
    : VirtualBusServer(std::vector<std::string>{name}, std::vector<BusSpec>{spec}, clock, tick_period_ns) {}

VirtualBusServer::VirtualBusServer(const std::vector<std::string>& names, const std::vector<BusSpec>& specs, BusClock clock,
                                   std::uint64_t tick_period_ns, const FaultPlan& faults)
    : clock_(clock), tick_period_ns_(tick_period_ns), faults_(faults) {
  if (names.size() != specs.size() || names.empty()) throw std::invalid_argument("virtual bus: one name per bus, at least one bus");
  if (faults_.any() && (clock_ != BusClock::kVirtual || tick_period_ns_ == 0)) {
    throw std::invalid_argument("fault injection needs the lock-step bus (virtual time with a tick period)");
  }
  if (::pipe2(wake_fd_, O_CLOEXEC) != 0) throw std::runtime_error(std::string("virtual bus: pipe: ") + std::strerror(errno));
  const std::uint64_t t0 = clock_ == BusClock::kRealTime ? monotonic_ns() : 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    auto b = std::make_unique<Bus>();
    b->name = names[i];
    b->spec = specs[i];
    b->index = i;
    b->free_ns = t0;
    b->listen_fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    buses_.push_back(std::move(b));  // from here on the destructor closes it
    Bus& bus = *buses_.back();
    if (bus.listen_fd < 0) {
      close_all();
      throw std::runtime_error(std::string("virtual bus: socket: ") + std::strerror(errno));
    }
    socklen_t len = 0;
    const sockaddr_un a = abstract_address(bus.name, len);
    if (::bind(bus.listen_fd, reinterpret_cast<const sockaddr*>(&a), len) != 0 || ::listen(bus.listen_fd, 64) != 0) {
      const int e = errno;
      close_all();
      throw std::runtime_error("virtual bus '" + names[i] + "': " + (e == EADDRINUSE ? std::string("already served by another process") : std::strerror(e)));
    }
  }
  thread_ = std::thread([this] { serve(); });
}

void VirtualBusServer::close_all() {
  for (auto& b : buses_) {
    for (int c : b->clients) ::close(c);
    if (b->listen_fd >= 0) ::close(b->listen_fd);
    if (b->log != nullptr) {  // never closed: a walk that failed leaves no half-written log
      std::fclose(b->log);
      std::remove((b->log_path + ".tmp").c_str());
    }
  }
  buses_.clear();
  ::close(wake_fd_[0]);
  ::close(wake_fd_[1]);
}

VirtualBusServer::~VirtualBusServer() {
  const char stop = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_[1], &stop, 1);
  if (thread_.joinable()) thread_.join();
  close_all();
}

void VirtualBusServer::log_to(std::size_t bus, const std::string& path, const std::string& iface) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  Bus& b = *buses_.at(bus);
  b.log = std::fopen((path + ".tmp").c_str(), "w");
  if (b.log == nullptr) throw std::runtime_error("cannot write " + path + ".tmp: " + std::strerror(errno));
  b.log_path = path;
  b.log_iface = iface;
}

std::uint64_t VirtualBusServer::close_log(std::size_t bus) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  Bus& b = *buses_.at(bus);
  if (b.log == nullptr) return 0;
  std::fclose(b.log);
  b.log = nullptr;
  if (std::rename((b.log_path + ".tmp").c_str(), b.log_path.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + b.log_path + ".tmp: " + std::strerror(errno));
  }
  return b.logged;
}

VirtualBusStats VirtualBusServer::stats(std::size_t bus) const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return buses_.at(bus)->stats;
}

FaultCounters VirtualBusServer::fault_counters(std::size_t bus) const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return buses_.at(bus)->faults;
}

const std::string& VirtualBusServer::name(std::size_t bus) const { return buses_.at(bus)->name; }

void VirtualBusServer::finish_frame(Bus& b) {
  {  // counted before anyone can have received it
    std::lock_guard<std::mutex> lock(stats_mutex_);
    if (b.stats.frames == 0) b.stats.first_start_ns = b.in_flight_start;
    ++b.stats.frames;
    b.stats.busy_ns += b.in_flight_end - b.in_flight_start;
    b.stats.last_end_ns = b.in_flight_end;
    ++b.stats.frames_by_id[b.in_flight.w.id];
    --b.stats.queued;
  }
  b.free_ns = b.in_flight_end;
  b.busy = false;
  WireFrame out = b.in_flight.w;
  out.t_ns = b.in_flight_end;
  bool held_now = false;
  if (faults_.any()) {
    held_now = fault_frame(b);
  } else {
    deliver(b, out, b.in_flight.from);
  }
  if (b.held && !held_now) {  // the frame a reorder held back comes after this one
    const auto [w, from] = *b.held;
    b.held.reset();
    deliver(b, w, from);
  }
}

void VirtualBusServer::deliver(Bus& b, const WireFrame& w, int from) {
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    if (b.log != nullptr) {  // the log holds what the nodes got
      std::fputs(candump_line(from_wire(w), w.t_ns, b.log_iface).c_str(), b.log);
      ++b.logged;
    }
  }
  for (int c : b.clients) {
    if (c != from) ::send(c, &w, sizeof w, MSG_DONTWAIT | MSG_NOSIGNAL);
  }
}

void VirtualBusServer::withhold(Bus& b, const WireFrame& w, int from, std::uint64_t t_ns) {
  {  // counted before anyone can have received it, as every count here
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++b.faults.notices;
  }
  WireFrame notice{};
  notice.id = w.id;
  notice.flags = static_cast<std::uint8_t>((w.flags & kWireFd) | kWireWithheld);
  notice.t_ns = t_ns;
  for (int c : b.clients) {
    if (c != from) ::send(c, &notice, sizeof notice, MSG_DONTWAIT | MSG_NOSIGNAL);
  }
}

bool VirtualBusServer::fault_frame(Bus& b) {
  const FaultPlan& f = faults_;
  WireFrame out = b.in_flight.w;
  const int from = b.in_flight.from;
  const std::uint64_t end = b.in_flight_end;
  out.t_ns = end;
  const bool sync = out.id == can::kIdSync && out.len >= 6;
  bool held = false;
  if (sync) {  // the time master's tick (bytes 2-5), read before any fault touches the frame
    b.tick = static_cast<std::int64_t>(static_cast<std::uint32_t>(out.data[2]) | (static_cast<std::uint32_t>(out.data[3]) << 8) |
                                       (static_cast<std::uint32_t>(out.data[4]) << 16) | (static_cast<std::uint32_t>(out.data[5]) << 24));
    b.occurrence.clear();
  }
  const std::uint32_t nth = b.occurrence[out.id]++;
  const auto u = [&](std::uint64_t salt) {
    return fault_uniform(f.seed, (static_cast<std::uint64_t>(b.index) << 16) | out.id, static_cast<std::uint64_t>(b.tick + 1), nth, salt);
  };
  const double t_s = static_cast<double>(b.in_flight_start) * 1e-9;
  const std::uint64_t tick_end_ns = static_cast<std::uint64_t>(b.tick + 1) * tick_period_ns_;
  const auto count = [&](std::uint64_t FaultCounters::*field) {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++(b.faults.*field);
  };
  // 1. Windows: the bus off, a babbler holding it, a servo node stopped.
  // A servo node's frames: its three joints' feedback and its heartbeat.
  std::size_t leg = robot::kNumLegs;
  if (out.id >= can::kIdServoFeedback && out.id < can::servo_feedback_id(robot::kNumJoints)) leg = (out.id - can::kIdServoFeedback) / robot::kJointsPerLeg;
  if (out.id >= can::heartbeat_id(can::servo_node(0)) && out.id < can::heartbeat_id(can::servo_node(robot::kNumLegs))) {
    leg = out.id - can::heartbeat_id(can::servo_node(0));
  }
  const bool silenced = leg < robot::kNumLegs && any_covers(f.servo_stop, leg, t_s);
  if (any_covers(f.bus_off, b.index, t_s)) {
    count(&FaultCounters::off);
    withhold(b, out, from, end);
  } else if (any_covers(f.babble, b.index, t_s)) {
    count(&FaultCounters::starved);
    withhold(b, out, from, end);
    if (sync) {  // the babbler's frames, back to back for the whole tick, every node hears them
      WireFrame babble{};
      babble.id = 0x000;
      babble.len = 8;
      babble.flags = b.spec.kind == BusKind::kFd ? kWireFd : 0;
      const std::uint64_t each_ns = b.frame_ns(babble);
      const std::uint64_t frames = tick_period_ns_ / each_ns;
      {
        std::lock_guard<std::mutex> lock(stats_mutex_);
        b.faults.babble_frames += frames;
      }
      for (std::uint64_t i = 0; i < frames; ++i) {
        for (std::size_t k = 0; k < 8; ++k) babble.data[k] = static_cast<std::uint8_t>(256.0 * u(100 + i * 8 + k));
        babble.t_ns = end + (i + 1) * each_ns;
        deliver(b, babble, -1);
      }
    }
  } else if (silenced) {
    count(&FaultCounters::silenced);
    withhold(b, out, from, end);
  } else if (b.burst_left > 0 || u(1) < f.burst) {
    // 2. Losses: a burst in progress or starting here, or a random one.
    b.burst_left = b.burst_left > 0 ? b.burst_left - 1 : f.burst_frames - 1;
    count(&FaultCounters::lost);
    withhold(b, out, from, end);
  } else if (u(2) < f.loss) {
    count(&FaultCounters::lost);
    withhold(b, out, from, end);
  } else if (u(4) < f.corrupt && out.len > 0) {
    // 3. What reaches the nodes, and how — one fault a frame: corrupted after the CRC (the E2E
    //    check must catch it), late, twice, or out of order.
    const std::uint32_t bits = 1 + static_cast<std::uint32_t>(u(5) * f.corrupt_bits);
    const std::uint32_t span = static_cast<std::uint32_t>(out.len) * 8U;
    std::uint32_t flipped[8] = {};
    for (std::uint32_t i = 0; i < bits && i < span; ++i) {
      std::uint32_t bit = static_cast<std::uint32_t>(u(6 + i) * span);
      while (std::find(flipped, flipped + i, bit) != flipped + i) bit = (bit + 1) % span;  // distinct bits
      flipped[i] = bit;
      out.data[bit / 8] = static_cast<std::uint8_t>(out.data[bit / 8] ^ (1U << (bit % 8)));
    }
    count(&FaultCounters::corrupted);
    deliver(b, out, from);
  } else {
    const double delay_s = f.delay_s + f.jitter_s * u(3);
    if (delay_s > 0) {
      count(&FaultCounters::delayed);
      out.t_ns = end + static_cast<std::uint64_t>(delay_s * 1e9 + 0.5);
    }
    if (delay_s > 0 && b.tick >= 0 && out.t_ns >= tick_end_ns) {  // late for its tick
      count(&FaultCounters::late);
      withhold(b, out, from, end);
      b.delayed.push_back({out, from, out.t_ns});
    } else if (delay_s == 0 && u(15) < f.duplicate) {
      count(&FaultCounters::duplicated);
      deliver(b, out, from);
      deliver(b, out, from);
    } else if (delay_s == 0 && u(14) < f.reorder && !sync && !b.pending.empty() && !b.held) {
      // Swapped with the next frame on the wire (never SYNC, which opens each tick). Whether one
      // is already waiting when this one ends depends on the nodes' threads: the count of swaps
      // varies a little between runs, what the nodes read of a tick does not.
      count(&FaultCounters::reordered);
      b.held = std::make_pair(out, from);
      held = true;
    } else {
      deliver(b, out, from);
    }
  }
  // Late frames due in the tick this SYNC opens arrive now, marked late: past the deadline of
  // the tick they land in (a lock-stepped node reads them after its tick, as a real one would
  // have computed before they came). Right behind SYNC, so a node always has them before it
  // can have that tick's frames.
  if (sync) {
    for (auto it = b.delayed.begin(); it != b.delayed.end();) {
      if (it->due_ns < tick_end_ns) {
        WireFrame w = it->w;
        w.flags = static_cast<std::uint8_t>(w.flags | kWireLate);
        w.t_ns = end;
        deliver(b, w, it->from);
        it = b.delayed.erase(it);
      } else {
        ++it;
      }
    }
  }
  return held;
}

void VirtualBusServer::start_frame(Bus& b) const {
  std::uint64_t start = b.free_ns;
  if (clock_ == BusClock::kRealTime) {  // the wire may have been idle: it starts with the first frame ready
    std::uint64_t earliest = b.pending.front().ready_ns;
    for (const Pending& p : b.pending) earliest = std::min(earliest, p.ready_ns);
    start = std::max(b.free_ns, earliest);
  }
  auto best = b.pending.end();
  for (auto it = b.pending.begin(); it != b.pending.end(); ++it) {
    if (clock_ == BusClock::kRealTime && it->ready_ns > start) continue;
    if (best == b.pending.end() || it->w.id < best->w.id || (it->w.id == best->w.id && it->seq < best->seq)) best = it;
  }
  b.in_flight = *best;
  b.busy = true;
  b.pending.erase(best);
  if (clock_ == BusClock::kVirtual && tick_period_ns_ > 0 && b.in_flight.w.id == can::kIdSync && b.in_flight.w.len >= 6) {
    // The time master's tick number (bytes 2-5): the bus clock catches up with the plant's.
    const WireFrame& w = b.in_flight.w;
    const std::uint64_t tick = static_cast<std::uint64_t>(w.data[2]) | (static_cast<std::uint64_t>(w.data[3]) << 8) |
                               (static_cast<std::uint64_t>(w.data[4]) << 16) | (static_cast<std::uint64_t>(w.data[5]) << 24);
    start = std::max(start, tick * tick_period_ns_);
  }
  b.in_flight_start = start;
  b.in_flight_end = start + b.frame_ns(b.in_flight.w);
}

void VirtualBusServer::serve() {
  // Frames last tens of microseconds; Linux's default 50 µs timer slack would stretch each one.
  ::prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  std::uint64_t seq = 0;
  std::vector<pollfd> fds;
  std::vector<Bus*> fd_bus;  // the bus of each entry of fds
  for (;;) {
    // 1. On each bus: finish the frame on the wire when its time has come (deliver it to every
    //    other node), then start the next: the lowest id among those waiting wins.
    const std::uint64_t now = clock_ == BusClock::kRealTime ? monotonic_ns() : 0;
    std::uint64_t next_end = std::numeric_limits<std::uint64_t>::max();
    for (auto& bp : buses_) {
      Bus& b = *bp;
      if (b.busy && (clock_ == BusClock::kVirtual || now >= b.in_flight_end)) finish_frame(b);
      if (!b.busy && !b.pending.empty()) start_frame(b);
      if (b.busy) next_end = std::min(next_end, b.in_flight_end);
    }
    // 2. Wait for input, or for the first frame on a wire to end (virtual time never waits).
    fds.assign({{wake_fd_[0], POLLIN, 0}});
    fd_bus.assign({nullptr});
    for (auto& b : buses_) {
      fds.push_back({b->listen_fd, POLLIN, 0});
      fd_bus.push_back(b.get());
    }
    const std::size_t first_client = fds.size();
    for (auto& b : buses_) {
      for (int c : b->clients) {
        fds.push_back({c, POLLIN, 0});
        fd_bus.push_back(b.get());
      }
    }
    timespec timeout{};
    timespec* wait = nullptr;
    if (next_end != std::numeric_limits<std::uint64_t>::max()) {
      const std::uint64_t t = clock_ == BusClock::kRealTime ? monotonic_ns() : next_end;
      const std::uint64_t left = next_end > t ? next_end - t : 0;
      timeout.tv_sec = static_cast<time_t>(left / 1'000'000'000ULL);
      timeout.tv_nsec = static_cast<long>(left % 1'000'000'000ULL);
      wait = &timeout;
    }
    if (::ppoll(fds.data(), fds.size(), wait, nullptr) < 0 && errno != EINTR) return;
    if ((fds[0].revents & POLLIN) != 0) return;
    // 3. New nodes, and the frames nodes sent.
    for (std::size_t i = 1; i < first_client; ++i) {
      if ((fds[i].revents & POLLIN) == 0) continue;
      const int c = ::accept4(fds[i].fd, nullptr, nullptr, SOCK_CLOEXEC);
      if (c >= 0) {
        const int buf = 1 << 20;
        ::setsockopt(c, SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
        fd_bus[i]->clients.push_back(c);
      }
    }
    for (std::size_t i = first_client; i < fds.size(); ++i) {
      if ((fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      Bus& b = *fd_bus[i];
      for (;;) {
        WireFrame w{};
        const ssize_t n = ::recv(fds[i].fd, &w, sizeof w, MSG_DONTWAIT);
        if (n == static_cast<ssize_t>(sizeof w)) {
          const bool fd_frame = (w.flags & kWireFd) != 0;
          if (!can::valid_length(w.len, fd_frame) || (fd_frame && b.spec.kind == BusKind::kClassic)) continue;  // not on this bus
          b.pending.push_back({w, fds[i].fd, clock_ == BusClock::kRealTime ? monotonic_ns() : 0, seq++});
          std::lock_guard<std::mutex> lock(stats_mutex_);
          ++b.stats.queued;
          continue;
        }
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
          ::close(fds[i].fd);
          b.clients.erase(std::remove(b.clients.begin(), b.clients.end(), fds[i].fd), b.clients.end());
        }
        break;
      }
    }
  }
}

// ---- the client side ---------------------------------------------------------------------

namespace {

class VirtualPort final : public Port {
 public:
  VirtualPort(const std::string& name, bool fd_frames) : name_(name), fd_frames_(fd_frames) {
    fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error(std::string("virtual bus: socket: ") + std::strerror(errno));
    socklen_t len = 0;
    const sockaddr_un a = abstract_address(name, len);
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), len) != 0) {
      const int e = errno;
      ::close(fd_);
      throw NoSuchBus("no virtual bus '" + name + "' on this host (" + std::strerror(e) +
                               "): start the simulator first, which serves it");
    }
  }
  ~VirtualPort() override { ::close(fd_); }

  void send(const can::Frame& f) override { send(&f, 1); }

  void send(const can::Frame* frames, std::size_t n) override {
    constexpr std::size_t kBatch = 64;
    for (std::size_t done = 0; done < n;) {
      const std::size_t k = std::min(kBatch, n - done);
      std::array<WireFrame, kBatch> w{};
      std::array<iovec, kBatch> iov{};
      std::array<mmsghdr, kBatch> msgs{};
      for (std::size_t i = 0; i < k; ++i) {
        w[i] = to_wire(frames[done + i]);
        if (fd_frames_) w[i].flags |= kWireFd;  // an FD node sends FD frames
        iov[i] = {&w[i], sizeof(WireFrame)};
        msgs[i].msg_hdr.msg_iov = &iov[i];
        msgs[i].msg_hdr.msg_iovlen = 1;
      }
      const int sent = ::sendmmsg(fd_, msgs.data(), static_cast<unsigned>(k), MSG_NOSIGNAL);
      if (sent <= 0) throw std::runtime_error("virtual bus " + name_ + " is gone: " + std::strerror(errno));
      done += static_cast<std::size_t>(sent);
    }
  }
  using Port::send;

  bool receive(Received& r, int timeout_ms) override {
    if (timeout_ms != 0) {  // "just look" needs no poll: one non-blocking recv (a syscall costs here)
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, timeout_ms) <= 0) return false;
    }
    WireFrame w{};
    const ssize_t n = ::recv(fd_, &w, sizeof w, MSG_DONTWAIT);
    if (n != static_cast<ssize_t>(sizeof w)) {
      if (n == 0) throw BusClosed("virtual bus " + name_ + " closed");
      return false;
    }
    r.frame = from_wire(w);
    r.t_ns = w.t_ns;
    r.withheld = (w.flags & kWireWithheld) != 0;
    r.late = (w.flags & kWireLate) != 0;
    return true;
  }

  int fd() const override { return fd_; }
  std::string name() const override { return "virtual:" + name_; }

 private:
  std::string name_;
  bool fd_frames_;
  int fd_ = -1;
};

}  // namespace

std::unique_ptr<Port> open_virtual_port(const std::string& name, bool fd_frames) {
  return std::make_unique<VirtualPort>(name, fd_frames);
}

}  // namespace boogie::bus
