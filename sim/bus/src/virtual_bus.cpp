#include "boogie/bus/virtual_bus.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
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

}  // namespace

std::string virtual_bus_address(const std::string& name) { return "boogie-can-" + name; }

VirtualBusServer::VirtualBusServer(const std::string& name, const BusSpec& spec, BusClock clock, std::uint64_t tick_period_ns)
    : name_(name), spec_(spec), clock_(clock), tick_period_ns_(tick_period_ns) {
  listen_fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error(std::string("virtual bus: socket: ") + std::strerror(errno));
  socklen_t len = 0;
  const sockaddr_un a = abstract_address(name, len);
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&a), len) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    throw std::runtime_error("virtual bus '" + name + "': " + (e == EADDRINUSE ? std::string("already served by another process") : std::strerror(e)));
  }
  if (::listen(listen_fd_, 64) != 0 || ::pipe2(wake_fd_, O_CLOEXEC) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    throw std::runtime_error("virtual bus '" + name + "': " + std::strerror(e));
  }
  thread_ = std::thread([this] { serve(); });
}

VirtualBusServer::~VirtualBusServer() {
  const char stop = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_[1], &stop, 1);
  if (thread_.joinable()) thread_.join();
  if (log_ != nullptr) {  // never closed: a walk that failed leaves no half-written log
    std::fclose(log_);
    std::remove((log_path_ + ".tmp").c_str());
  }
  ::close(listen_fd_);
  ::close(wake_fd_[0]);
  ::close(wake_fd_[1]);
}

void VirtualBusServer::log_to(const std::string& path, const std::string& iface) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  log_ = std::fopen((path + ".tmp").c_str(), "w");
  if (log_ == nullptr) throw std::runtime_error("cannot write " + path + ".tmp: " + std::strerror(errno));
  log_path_ = path;
  log_iface_ = iface;
}

std::uint64_t VirtualBusServer::close_log() {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  if (log_ == nullptr) return 0;
  std::fclose(log_);
  log_ = nullptr;
  if (std::rename((log_path_ + ".tmp").c_str(), log_path_.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + log_path_ + ".tmp: " + std::strerror(errno));
  }
  return logged_;
}

VirtualBusStats VirtualBusServer::stats() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return stats_;
}

void VirtualBusServer::serve() {
  // Frames last tens of microseconds; Linux's default 50 µs timer slack would stretch each one.
  ::prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  std::vector<int> clients;
  std::vector<Pending> pending;
  bool busy = false;  // a frame is on the wire
  Pending in_flight{};
  std::uint64_t in_flight_start = 0;
  std::uint64_t in_flight_end = 0;
  std::uint64_t bus_free_ns = clock_ == BusClock::kRealTime ? monotonic_ns() : 0;
  std::uint64_t seq = 0;
  const auto frame_ns = [&](const WireFrame& w) {
    const bool fd = (w.flags & kWireFd) != 0;
    const double s = fd ? fd_frame_s(can::fd_frame_length(w.len), spec_.nominal_bps, spec_.data_bps) : classic_frame_s(w.len, spec_.nominal_bps);
    return static_cast<std::uint64_t>(s * 1e9 + 0.5);
  };
  for (;;) {
    // 1. Finish the frame on the wire when its time has come: deliver it to every other node.
    const std::uint64_t now = clock_ == BusClock::kRealTime ? monotonic_ns() : bus_free_ns;
    if (busy && (clock_ == BusClock::kVirtual || now >= in_flight_end)) {
      {  // counted (and logged) before anyone can have received it
        std::lock_guard<std::mutex> lock(stats_mutex_);
        if (log_ != nullptr) {
          std::fputs(candump_line(from_wire(in_flight.w), in_flight_end, log_iface_).c_str(), log_);
          ++logged_;
        }
        if (stats_.frames == 0) stats_.first_start_ns = in_flight_start;
        ++stats_.frames;
        stats_.busy_ns += in_flight_end - in_flight_start;
        stats_.last_end_ns = in_flight_end;
        ++stats_.frames_by_id[in_flight.w.id];
      }
      WireFrame out = in_flight.w;
      out.t_ns = in_flight_end;
      for (int c : clients) {
        if (c != in_flight.from) ::send(c, &out, sizeof out, MSG_DONTWAIT | MSG_NOSIGNAL);
      }
      bus_free_ns = in_flight_end;
      busy = false;
    }
    // 2. Start the next frame: when the bus frees, the lowest id among those waiting wins.
    if (!busy && !pending.empty()) {
      std::uint64_t start = bus_free_ns;
      if (clock_ == BusClock::kRealTime) {
        std::uint64_t earliest = pending.front().ready_ns;
        for (const Pending& p : pending) earliest = std::min(earliest, p.ready_ns);
        start = std::max(bus_free_ns, earliest);
      }
      auto best = pending.end();
      for (auto it = pending.begin(); it != pending.end(); ++it) {
        if (clock_ == BusClock::kRealTime && it->ready_ns > start) continue;
        if (best == pending.end() || it->w.id < best->w.id || (it->w.id == best->w.id && it->seq < best->seq)) best = it;
      }
      in_flight = *best;
      busy = true;
      pending.erase(best);
      if (clock_ == BusClock::kVirtual && tick_period_ns_ > 0 && in_flight.w.id == can::kIdSync && in_flight.w.len >= 6) {
        // The time master's tick number (bytes 2-5): the bus clock catches up with the plant's.
        const std::uint64_t tick = static_cast<std::uint64_t>(in_flight.w.data[2]) | (static_cast<std::uint64_t>(in_flight.w.data[3]) << 8) |
                                   (static_cast<std::uint64_t>(in_flight.w.data[4]) << 16) | (static_cast<std::uint64_t>(in_flight.w.data[5]) << 24);
        start = std::max(start, tick * tick_period_ns_);
      }
      in_flight_start = start;
      in_flight_end = start + frame_ns(in_flight.w);
    }
    // 3. Wait for input, or for the frame on the wire to end (virtual time never waits for it).
    std::vector<pollfd> fds{{wake_fd_[0], POLLIN, 0}, {listen_fd_, POLLIN, 0}};
    for (int c : clients) fds.push_back({c, POLLIN, 0});
    timespec timeout{};
    timespec* wait = nullptr;
    if (busy) {
      const std::uint64_t t = clock_ == BusClock::kRealTime ? monotonic_ns() : in_flight_end;
      const std::uint64_t left = in_flight_end > t ? in_flight_end - t : 0;
      timeout.tv_sec = static_cast<time_t>(left / 1'000'000'000ULL);
      timeout.tv_nsec = static_cast<long>(left % 1'000'000'000ULL);
      wait = &timeout;
    }
    if (::ppoll(fds.data(), fds.size(), wait, nullptr) < 0 && errno != EINTR) return;
    if ((fds[0].revents & POLLIN) != 0) break;
    if ((fds[1].revents & POLLIN) != 0) {
      const int c = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (c >= 0) {
        const int buf = 1 << 20;
        ::setsockopt(c, SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
        clients.push_back(c);
      }
    }
    for (std::size_t i = 2; i < fds.size(); ++i) {
      if ((fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      for (;;) {
        WireFrame w{};
        const ssize_t n = ::recv(fds[i].fd, &w, sizeof w, MSG_DONTWAIT);
        if (n == static_cast<ssize_t>(sizeof w)) {
          const bool fd_frame = (w.flags & kWireFd) != 0;
          if (!can::valid_length(w.len, fd_frame) || (fd_frame && spec_.kind == BusKind::kClassic)) continue;  // not on this bus
          pending.push_back({w, fds[i].fd, clock_ == BusClock::kRealTime ? monotonic_ns() : 0, seq++});
          continue;
        }
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
          ::close(fds[i].fd);
          clients.erase(std::remove(clients.begin(), clients.end(), fds[i].fd), clients.end());
        }
        break;
      }
    }
  }
  for (int c : clients) ::close(c);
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
      throw std::runtime_error("no virtual bus '" + name + "' on this host (" + std::strerror(e) +
                               "): start the simulator first, which serves it");
    }
  }
  ~VirtualPort() override { ::close(fd_); }

  void send(const can::Frame& f) override {
    WireFrame w = to_wire(f);
    if (fd_frames_) w.flags |= kWireFd;  // an FD node sends FD frames
    if (::send(fd_, &w, sizeof w, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof w)) {
      throw std::runtime_error("virtual bus " + name_ + " is gone: " + std::strerror(errno));
    }
  }

  bool receive(Received& r, int timeout_ms) override {
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready <= 0) return false;
    WireFrame w{};
    const ssize_t n = ::recv(fd_, &w, sizeof w, 0);
    if (n != static_cast<ssize_t>(sizeof w)) {
      if (n == 0) throw std::runtime_error("virtual bus " + name_ + " closed");
      return false;
    }
    r.frame = from_wire(w);
    r.t_ns = w.t_ns;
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
