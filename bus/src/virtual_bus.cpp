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
#include <cstdio>
#include <deque>
#include <ctime>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "boogie/bus/candump_log.hpp"
#include "boogie/bus/port.hpp"
#include "boogie/bus/timing.hpp"
#include "boogie/common/can/protocol.hpp"
#include "fault_injector.hpp"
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

/// FNV-1a, 64 bit, of the names joined: the group socket's name, short whatever the buses' names.
std::string group_name(const std::vector<std::string>& names) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const std::string& n : names) {
    for (const char c : n + ",") h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return std::string("group-") + hex;
}

/// Sends `n` frames on `fd` as messages of up to kMaxFramesPerMessage each; false if one did not go whole.
bool send_messages(int fd, const WireFrame* frames, std::size_t n, int flags) {
  for (std::size_t done = 0; done < n; done += kMaxFramesPerMessage) {
    const std::size_t k = std::min(kMaxFramesPerMessage, n - done);
    if (::send(fd, frames + done, k * sizeof(WireFrame), flags | MSG_NOSIGNAL) != static_cast<ssize_t>(k * sizeof(WireFrame))) return false;
  }
  return true;
}

/// A non-blocking SEQPACKET socket listening on the abstract name of `name`; -1 with errno set.
int listen_on(const std::string& name) {
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return -1;
  socklen_t len = 0;
  const sockaddr_un a = abstract_address(name, len);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), len) != 0 || ::listen(fd, 64) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    return -1;
  }
  return fd;
}

}  // namespace

/// A node's connection: to one bus, or (a group connection) to every bus of the server; and what
/// the buses delivered to it since the last flush.
struct VirtualBusServer::Connection {
  int fd;
  bool group;
  std::size_t bus;  // a one-bus connection's
  std::vector<WireFrame> out;
};

/// The serving loop's buffers, kept between iterations.
struct VirtualBusServer::Io {
  static constexpr std::size_t kMessagesPerRead = 4;
  std::uint64_t seq = 0;
  std::vector<pollfd> fds;
  std::vector<Connection*> fd_connection;  // the connection of each entry of fds from the first connection on
  std::vector<WireFrame> in = std::vector<WireFrame>(kMessagesPerRead * kMaxFramesPerMessage);  // the messages of one read
  std::array<iovec, kMessagesPerRead> iov{};
  std::array<mmsghdr, kMessagesPerRead> msgs{};
};

/// One bus's wire: its nodes, the frames waiting for it, the frame on it, what it measured.
struct VirtualBusServer::Bus {
  std::size_t index;
  std::string name;
  BusSpec spec;
  int listen_fd = -1;
  std::vector<Connection*> clients;  // the connections on it (owned by the server)
  std::uint64_t unflushed = 0;  // frames settled whose deliveries wait in the connections' `out`
  std::vector<Pending> pending;
  bool busy = false;  // a frame is on the wire
  Pending in_flight{};
  std::uint64_t in_flight_start = 0;
  std::uint64_t in_flight_end = 0;
  std::uint64_t free_ns = 0;  // when the wire last became free
  VirtualBusStats stats;      // guarded by stats_mutex_, as is the log
  std::unique_ptr<CandumpLog> log;
  std::unique_ptr<FaultInjector> faults;  // none without a fault plan
};

std::string virtual_bus_address(const std::string& name) { return "boogie-can-" + name; }

VirtualBusServer::VirtualBusServer(const std::string& name, const BusSpec& spec, BusClock clock, std::uint64_t tick_period_ns)
    : VirtualBusServer(std::vector<std::string>{name}, std::vector<BusSpec>{spec}, clock, tick_period_ns) {}

VirtualBusServer::VirtualBusServer(const std::vector<std::string>& names, const std::vector<BusSpec>& specs, BusClock clock,
                                   std::uint64_t tick_period_ns, const FaultPlan& faults, Serving serving)
    : clock_(clock), tick_period_ns_(tick_period_ns) {
  if (names.size() != specs.size() || names.empty()) throw std::invalid_argument("virtual bus: one name per bus, at least one bus");
  if (faults.any() && (clock_ != BusClock::kVirtual || tick_period_ns_ == 0)) {
    throw std::invalid_argument("fault injection needs the lock-step bus (virtual time with a tick period)");
  }
  if (::pipe2(wake_fd_, O_CLOEXEC) != 0) throw std::runtime_error(std::string("virtual bus: pipe: ") + std::strerror(errno));
  const std::uint64_t t0 = clock_ == BusClock::kRealTime ? monotonic_ns() : 0;
  const auto listen_or_throw = [&](const std::string& name, const std::string& what) {
    const int fd = listen_on(name);
    if (fd >= 0) return fd;
    const int e = errno;
    close_all();
    throw std::runtime_error("virtual bus '" + what + "': " + (e == EADDRINUSE ? std::string("already served by another process") : std::strerror(e)));
  };
  for (std::size_t i = 0; i < names.size(); ++i) {
    auto b = std::make_unique<Bus>();
    b->index = i;
    b->name = names[i];
    b->spec = specs[i];
    if (faults.any()) b->faults = std::make_unique<FaultInjector>(faults, i, specs[i], tick_period_ns_);
    b->free_ns = t0;
    buses_.push_back(std::move(b));  // from here on the destructor closes its socket
    buses_.back()->listen_fd = listen_or_throw(names[i], names[i]);
  }
  if (names.size() > 1) group_listen_fd_ = listen_or_throw(group_name(names), names.front() + " (its group)");
  io_ = std::make_unique<Io>();
  if (serving == Serving::kOwnThread) thread_ = std::thread([this] { serve(); });
}

void VirtualBusServer::close_all() {
  for (const auto& c : connections_) ::close(c->fd);
  connections_.clear();
  if (group_listen_fd_ >= 0) ::close(group_listen_fd_);
  group_listen_fd_ = -1;
  for (auto& b : buses_) {
    if (b->listen_fd >= 0) ::close(b->listen_fd);
    b->log.reset();  // never closed: a walk that failed leaves no half-written log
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
  buses_.at(bus)->log = std::make_unique<CandumpLog>(path, iface);
}

std::uint64_t VirtualBusServer::close_log(std::size_t bus) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  Bus& b = *buses_.at(bus);
  if (!b.log) return 0;
  const std::uint64_t lines = b.log->close();
  b.log.reset();
  return lines;
}

VirtualBusStats VirtualBusServer::stats(std::size_t bus) const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return buses_.at(bus)->stats;
}

FaultCounters VirtualBusServer::fault_counters(std::size_t bus) const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  const Bus& b = *buses_.at(bus);
  return b.faults ? b.faults->counters() : FaultCounters{};
}

const std::string& VirtualBusServer::name(std::size_t bus) const { return buses_.at(bus)->name; }

/// Where a bus's fault injector sends its verdicts: the bus's nodes.
struct VirtualBusServer::Sink final : FaultSink {
  Sink(VirtualBusServer& s, Bus& b) : server(s), bus(b) {}
  void deliver(const WireFrame& w, int from) override { server.deliver(bus, w, from); }
  void withhold(const WireFrame& notice, int from) override {
    WireFrame w = notice;
    w.bus = static_cast<std::uint8_t>(bus.index);
    for (Connection* c : bus.clients) {
      if (c->fd != from) c->out.push_back(w);
    }
  }
  VirtualBusServer& server;
  Bus& bus;
};

void VirtualBusServer::finish_frame(Bus& b) {
  {  // counted before anyone can have received it
    std::lock_guard<std::mutex> lock(stats_mutex_);
    b.stats.add(b.in_flight.w.id, b.in_flight_start, b.in_flight_end);
    --b.stats.queued;
  }
  b.free_ns = b.in_flight_end;
  b.busy = false;
  WireFrame out = b.in_flight.w;
  out.t_ns = b.in_flight_end;
  if (b.faults) {
    Sink sink(*this, b);
    b.faults->pass(out, b.in_flight.from, b.in_flight_start, b.in_flight_end, !b.pending.empty(), sink);
  } else {
    deliver(b, out, b.in_flight.from);
  }
  ++b.unflushed;
}

void VirtualBusServer::flush() {
  for (const auto& c : connections_) {
    send_messages(c->fd, c->out.data(), c->out.size(), MSG_DONTWAIT);  // a node that does not read loses what it did not take
    c->out.clear();
  }
  std::lock_guard<std::mutex> lock(stats_mutex_);  // settled: handed on, in the nodes' sockets
  for (auto& b : buses_) {
    b->stats.settled += b->unflushed;
    b->unflushed = 0;
  }
}

void VirtualBusServer::accept_all(int listen_fd, Bus* bus) {
  // Every node waiting, before any frame is read: a frame reaches every node connected before it was sent.
  for (int fd; (fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC)) >= 0;) {
    const int buf = 1 << 20;
    ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
    connections_.push_back(std::make_unique<Connection>(Connection{fd, bus == nullptr, bus != nullptr ? bus->index : 0, {}}));
    Connection* c = connections_.back().get();
    for (auto& b : buses_) {
      if (bus == nullptr || b.get() == bus) b->clients.push_back(c);
    }
  }
}

void VirtualBusServer::take(Connection& c, const WireFrame& w, std::uint64_t seq) {
  const std::size_t index = c.group ? w.bus : c.bus;
  if (index >= buses_.size()) return;  // not the protocol's
  Bus& b = *buses_[index];
  const bool fd_frame = (w.flags & kWireFd) != 0;
  if (!can::valid_length(w.len, fd_frame) || (fd_frame && b.spec.kind == BusKind::kClassic)) return;  // not on this bus
  b.pending.push_back({w, c.fd, clock_ == BusClock::kRealTime ? monotonic_ns() : 0, seq});
  std::lock_guard<std::mutex> lock(stats_mutex_);
  ++b.stats.queued;
}

void VirtualBusServer::drop(Connection* c) {
  ::close(c->fd);
  for (auto& b : buses_) b->clients.erase(std::remove(b->clients.begin(), b->clients.end(), c), b->clients.end());
  connections_.erase(std::remove_if(connections_.begin(), connections_.end(), [c](const auto& p) { return p.get() == c; }), connections_.end());
}

void VirtualBusServer::deliver(Bus& b, const WireFrame& w, int from) {
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    if (b.log && (w.flags & kWireWithheld) == 0) {  // the log holds the frames the nodes got (a notice is none)
      b.log->write(from_wire(w), w.t_ns);
    }
  }
  WireFrame out = w;
  out.bus = static_cast<std::uint8_t>(b.index);
  for (Connection* c : b.clients) {
    if (c->fd != from) c->out.push_back(out);
  }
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
  if (clock_ == BusClock::kVirtual && tick_period_ns_ > 0) {
    // The time master's tick: the bus clock catches up with the plant's.
    if (const std::optional<std::uint32_t> tick = sync_tick(b.in_flight.w)) start = std::max(start, *tick * tick_period_ns_);
  }
  b.in_flight_start = start;
  b.in_flight_end = start + wire_frame_ns(b.in_flight.w, b.spec);
}

std::uint64_t VirtualBusServer::run_wires() {
  // On each bus: finish the frame on the wire when its time has come (deliver it to every other
  // node), then start the next: the lowest id among those waiting wins. Virtual time runs the
  // wires until nothing waits; then each connection gets what was delivered to it, on every bus,
  // in one message. Returns when the first frame on a wire ends (real time), or the maximum.
  const std::uint64_t now = clock_ == BusClock::kRealTime ? monotonic_ns() : 0;
  std::uint64_t next_end = std::numeric_limits<std::uint64_t>::max();
  for (auto& bp : buses_) {
    Bus& b = *bp;
    if (clock_ == BusClock::kVirtual) {
      while (b.busy || !b.pending.empty()) {
        if (b.busy) finish_frame(b);
        if (!b.pending.empty()) start_frame(b);
      }
    } else {
      if (b.busy && now >= b.in_flight_end) finish_frame(b);
      if (!b.busy && !b.pending.empty()) start_frame(b);
      if (b.busy) next_end = std::min(next_end, b.in_flight_end);
    }
  }
  flush();
  return next_end;
}

bool VirtualBusServer::wait_and_read(const timespec* wait) {
  Io& io = *io_;
  io.fds.assign({{wake_fd_[0], POLLIN, 0}});
  for (auto& b : buses_) io.fds.push_back({b->listen_fd, POLLIN, 0});
  if (group_listen_fd_ >= 0) io.fds.push_back({group_listen_fd_, POLLIN, 0});
  const std::size_t first_connection = io.fds.size();
  io.fd_connection.clear();
  for (const auto& c : connections_) {
    io.fds.push_back({c->fd, POLLIN, 0});
    io.fd_connection.push_back(c.get());
  }
  if (::ppoll(io.fds.data(), io.fds.size(), wait, nullptr) < 0 && errno != EINTR) return false;
  if ((io.fds[0].revents & POLLIN) != 0) return false;
  // New nodes, and the frames nodes sent.
  for (std::size_t i = 1; i < first_connection; ++i) {
    if ((io.fds[i].revents & POLLIN) != 0) accept_all(io.fds[i].fd, i - 1 < buses_.size() ? buses_[i - 1].get() : nullptr);
  }
  for (std::size_t i = first_connection; i < io.fds.size(); ++i) {
    if ((io.fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
    Connection* c = io.fd_connection[i - first_connection];
    // Every message waiting, in one call (recvmmsg returns what it has, at least the one poll saw).
    for (std::size_t m = 0; m < Io::kMessagesPerRead; ++m) {
      io.iov[m] = {io.in.data() + m * kMaxFramesPerMessage, kMaxFramesPerMessage * sizeof(WireFrame)};
      io.msgs[m] = {};
      io.msgs[m].msg_hdr.msg_iov = &io.iov[m];
      io.msgs[m].msg_hdr.msg_iovlen = 1;
    }
    const int got = ::recvmmsg(c->fd, io.msgs.data(), Io::kMessagesPerRead, MSG_DONTWAIT, nullptr);
    if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) continue;
    bool closed = got < 0;
    for (int m = 0; m < got; ++m) {
      const std::size_t bytes = io.msgs[static_cast<std::size_t>(m)].msg_len;
      if (bytes == 0) closed = true;  // an empty record: the peer is gone
      if (bytes % sizeof(WireFrame) != 0) continue;  // not the protocol's
      const WireFrame* frames = io.in.data() + static_cast<std::size_t>(m) * kMaxFramesPerMessage;
      for (std::size_t k = 0; k < bytes / sizeof(WireFrame); ++k) take(*c, frames[k], io.seq++);
    }
    if (closed) drop(c);
  }
  return true;
}

void VirtualBusServer::serve() {
  // Frames last tens of microseconds; Linux's default 50 µs timer slack would stretch each one.
  ::prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  for (;;) {
    const std::uint64_t next_end = run_wires();
    // Wait for input, or for the first frame on a wire to end (virtual time never waits for one).
    timespec timeout{};
    timespec* wait = nullptr;
    if (next_end != std::numeric_limits<std::uint64_t>::max()) {
      const std::uint64_t t = monotonic_ns();
      const std::uint64_t left = next_end > t ? next_end - t : 0;
      timeout.tv_sec = static_cast<time_t>(left / 1'000'000'000ULL);
      timeout.tv_nsec = static_cast<long>(left % 1'000'000'000ULL);
      wait = &timeout;
    }
    if (!wait_and_read(wait)) return;
  }
}

void VirtualBusServer::pump(int timeout_ms) {
  if (thread_.joinable()) throw std::logic_error("virtual bus: pump() serves a bus that has no thread of its own");
  run_wires();
  const timespec wait{timeout_ms / 1000, static_cast<long>(timeout_ms % 1000) * 1'000'000L};
  wait_and_read(&wait);
  run_wires();  // what came, on the wires and handed on at once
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

  /// The frames in one message (kMaxFramesPerMessage at a time): one system call.
  void send(const can::Frame* frames, std::size_t n) override {
    std::array<WireFrame, kMaxFramesPerMessage> w{};
    for (std::size_t done = 0; done < n;) {
      const std::size_t k = std::min(kMaxFramesPerMessage, n - done);
      for (std::size_t i = 0; i < k; ++i) {
        w[i] = to_wire(frames[done + i]);
        if (fd_frames_) w[i].flags |= kWireFd;  // an FD node sends FD frames
      }
      if (!send_messages(fd_, w.data(), k, 0)) throw std::runtime_error("virtual bus " + name_ + " is gone: " + std::strerror(errno));
      done += k;
    }
  }
  using Port::send;

  void forward(const Received& r) override {
    WireFrame w = to_wire(r);
    if (fd_frames_) w.flags |= kWireFd;
    if (!send_messages(fd_, &w, 1, 0)) throw std::runtime_error("virtual bus " + name_ + " is gone: " + std::strerror(errno));
  }

  /// The next frame of the last message, or of the next one (one system call a message).
  bool receive(Received& r, int timeout_ms) override {
    if (next_ == held_) {
      if (timeout_ms != 0) {  // "just look" needs no poll: one non-blocking recv (a syscall costs here)
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, timeout_ms) <= 0) return false;
      }
      const ssize_t n = ::recv(fd_, in_.data(), in_.size() * sizeof(WireFrame), MSG_DONTWAIT);
      if (n == 0) throw BusClosed("virtual bus " + name_ + " closed");
      if (n <= 0 || static_cast<std::size_t>(n) % sizeof(WireFrame) != 0) return false;
      held_ = static_cast<std::size_t>(n) / sizeof(WireFrame);
      next_ = 0;
    }
    r = received_of(in_[next_++]);
    return true;
  }
  bool holds_frames() const override { return next_ < held_; }

  int fd() const override { return fd_; }
  std::string name() const override { return "virtual:" + name_; }

 private:
  std::string name_;
  bool fd_frames_;
  int fd_ = -1;
  std::array<WireFrame, kMaxFramesPerMessage> in_{};  // the last message received
  std::size_t held_ = 0;                              // its frames
  std::size_t next_ = 0;                              // the next of them to hand out
};

/// One connection for a node's ports on every bus of a server: what they send waits here until
/// flush() sends it all in one message; what arrives is sorted into each bus's queue.
class GroupConnection {
 public:
  GroupConnection(int fd, std::vector<std::string> names) : fd_(fd), names_(std::move(names)), in_(names_.size()) {}
  ~GroupConnection() {
    try {
      flush();
    } catch (const std::exception&) {  // the bus is gone: nothing to tell it
    }
    ::close(fd_);
  }
  GroupConnection(const GroupConnection&) = delete;
  GroupConnection& operator=(const GroupConnection&) = delete;

  void stage(const WireFrame& w) { out_.push_back(w); }
  void flush() {
    const bool sent = send_messages(fd_, out_.data(), out_.size(), 0);
    out_.clear();
    if (!sent) throw std::runtime_error("virtual bus " + names_.front() + " is gone: " + std::strerror(errno));
  }
  /// Bus `bus`'s next frame: from its queue, or from the messages waiting on the socket (one
  /// system call each), waiting up to `timeout_ms` for one if none is.
  ///
  /// A look (timeout 0) at an empty queue while another bus's still holds frames reads nothing:
  /// those frames came in the last message, so a sweep over the ports makes one read that
  /// finds the socket empty, not one per bus. A reader that must see everything repeats its
  /// sweep until one reads nothing (LinuxFirmware::drain does).
  bool next(std::size_t bus, Received& r, int timeout_ms) {
    flush();
    std::deque<Received>& q = in_[bus];
    const auto others_hold = [&] {
      for (const auto& other : in_) {
        if (!other.empty()) return true;
      }
      return false;
    };
    while (q.empty()) {
      if (timeout_ms == 0 && others_hold()) return false;
      if (timeout_ms != 0) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, timeout_ms) <= 0) return false;
      }
      const ssize_t n = ::recv(fd_, buffer_.data(), buffer_.size() * sizeof(WireFrame), MSG_DONTWAIT);
      if (n == 0) throw BusClosed("virtual bus " + names_[bus] + " closed");
      if (n < 0) return false;
      if (static_cast<std::size_t>(n) % sizeof(WireFrame) != 0) continue;  // not the protocol's
      for (std::size_t k = 0; k < static_cast<std::size_t>(n) / sizeof(WireFrame); ++k) {
        if (buffer_[k].bus < in_.size()) in_[buffer_[k].bus].push_back(received_of(buffer_[k]));
      }
    }
    r = q.front();
    q.pop_front();
    return true;
  }
  bool holds(std::size_t bus) const { return !in_[bus].empty(); }
  int fd() const { return fd_; }
  const std::string& name(std::size_t bus) const { return names_[bus]; }

 private:
  int fd_;
  std::vector<std::string> names_;
  std::vector<WireFrame> out_;
  std::vector<std::deque<Received>> in_;
  std::array<WireFrame, kMaxFramesPerMessage> buffer_{};
};

class GroupPort final : public Port {
 public:
  GroupPort(std::shared_ptr<GroupConnection> c, std::size_t bus, bool fd_frames) : c_(std::move(c)), bus_(bus), fd_frames_(fd_frames) {}
  /// Queued with the other buses' until flush() (or the next receive or wait) sends them.
  void send(const can::Frame& f) override { stage(to_wire(f)); }
  void forward(const Received& r) override { stage(to_wire(r)); }
  void flush() override { c_->flush(); }
  bool receive(Received& r, int timeout_ms) override { return c_->next(bus_, r, timeout_ms); }
  bool holds_frames() const override { return c_->holds(bus_); }
  int fd() const override { return c_->fd(); }
  std::string name() const override { return "virtual:" + c_->name(bus_); }

 private:
  void stage(WireFrame w) {
    if (fd_frames_) w.flags |= kWireFd;  // an FD node sends FD frames
    w.bus = static_cast<std::uint8_t>(bus_);
    c_->stage(w);
  }
  std::shared_ptr<GroupConnection> c_;
  std::size_t bus_;
  bool fd_frames_;
};

}  // namespace

std::vector<std::unique_ptr<Port>> open_virtual_group(const std::vector<std::string>& names, const std::vector<bool>& fd_frames) {
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("virtual bus: socket: ") + std::strerror(errno));
  socklen_t len = 0;
  const sockaddr_un a = abstract_address(group_name(names), len);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), len) != 0) {
    const int e = errno;
    ::close(fd);
    throw NoSuchBus("no virtual buses '" + names.front() + "'... served together on this host (" + std::strerror(e) + ")");
  }
  const auto c = std::make_shared<GroupConnection>(fd, names);
  std::vector<std::unique_ptr<Port>> ports;
  for (std::size_t b = 0; b < names.size(); ++b) ports.push_back(std::make_unique<GroupPort>(c, b, fd_frames.at(b)));
  return ports;
}

std::unique_ptr<Port> open_virtual_port(const std::string& name, bool fd_frames) {
  return std::make_unique<VirtualPort>(name, fd_frames);
}

}  // namespace boogie::bus
