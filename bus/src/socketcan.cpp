// Kernel SocketCAN: a raw CAN socket bound to one interface (vcan0, can0), classic or FD.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>

#include "boogie/bus/port.hpp"

namespace boogie::bus {

namespace {

// A marked frame's extended id (Port::forward): the base, the marks, the frame's own 11-bit id.
constexpr std::uint32_t kWithheldBit = 0x800;
constexpr std::uint32_t kLateBit = 0x1000;
constexpr std::uint32_t kMarkMask = kWithheldBit | kLateBit | CAN_SFF_MASK;
static_assert((kMarkedIdBase & kMarkMask) == 0 && kMarkedIdBase <= CAN_EFF_MASK);

class SocketCanPort final : public Port {
 public:
  SocketCanPort(const std::string& iface, bool fd_frames) : iface_(iface), fd_frames_(fd_frames) {
    fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) {
      if (errno == EAFNOSUPPORT) throw std::runtime_error("no CAN support in this kernel: use --can virtual:NAME");
      throw std::runtime_error(std::string("CAN socket: ") + std::strerror(errno));
    }
    if (iface.empty() || iface.size() >= IFNAMSIZ) {
      ::close(fd_);
      throw std::runtime_error("bad CAN interface name '" + iface + "'");
    }
    const unsigned index = ::if_nametoindex(iface.c_str());
    if (index == 0) {
      ::close(fd_);
      throw NoSuchBus("no CAN interface '" + iface + "' (create it: ip link add dev " + iface + " type vcan && ip link set " + iface + " up)");
    }
    if (fd_frames_) {
      const int on = 1;
      if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0) {
        ::close(fd_);
        throw std::runtime_error("CAN interface '" + iface + "' does not take CAN FD frames: " + std::strerror(errno));
      }
    }
    sockaddr_can a{};
    a.can_family = AF_CAN;
    a.can_ifindex = static_cast<int>(index);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const int e = errno;
      ::close(fd_);
      throw std::runtime_error("CAN interface '" + iface + "': bind: " + std::strerror(e));
    }
  }
  ~SocketCanPort() override { ::close(fd_); }

  void send(const can::Frame& f) override {
    if (f.fd && !fd_frames_) throw std::runtime_error(iface_ + ": an FD frame on a port opened for classic frames");
    if (fd_frames_) {  // an FD node sends FD frames
      canfd_frame c{};
      c.can_id = f.id;
      c.len = f.len;
      c.flags = CANFD_BRS;
      std::memcpy(c.data, f.data.data(), f.len);
      write_all(&c, sizeof c);
    } else {
      can_frame c{};
      c.can_id = f.id;
      c.len = f.len;
      std::memcpy(c.data, f.data.data(), f.len);
      write_all(&c, sizeof c);
    }
  }

  void forward(const Received& r) override {
    if (!r.withheld && !r.late) return send(r.frame);
    const std::uint32_t id = kMarkedIdBase | (r.withheld ? kWithheldBit : 0U) | (r.late ? kLateBit : 0U) | r.frame.id;
    canfd_frame c{};
    c.can_id = id | CAN_EFF_FLAG;
    c.len = r.frame.len;
    if (fd_frames_) c.flags = CANFD_BRS;
    std::memcpy(c.data, r.frame.data.data(), r.frame.len);
    write_all(&c, fd_frames_ ? sizeof(canfd_frame) : sizeof(can_frame));
  }

  bool receive(Received& r, int timeout_ms) override {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    canfd_frame c{};
    const ssize_t n = ::read(fd_, &c, sizeof c);
    if (n != static_cast<ssize_t>(CAN_MTU) && n != static_cast<ssize_t>(CANFD_MTU)) return false;
    if ((c.can_id & (CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0) return false;  // not ours
    const std::uint32_t eff = c.can_id & CAN_EFF_MASK;
    const bool extended = (c.can_id & CAN_EFF_FLAG) != 0;
    if (extended && (eff & ~kMarkMask) != kMarkedIdBase) return false;  // an extended id but no marked frame: not ours
    r.frame = {};
    r.frame.id = static_cast<std::uint16_t>(c.can_id & CAN_SFF_MASK);
    r.frame.len = c.len;
    r.frame.fd = n == static_cast<ssize_t>(CANFD_MTU);
    std::memcpy(r.frame.data.data(), c.data, c.len);
    r.t_ns = monotonic_ns();
    r.withheld = extended && (eff & kWithheldBit) != 0;
    r.late = extended && (eff & kLateBit) != 0;
    return true;
  }

  int fd() const override { return fd_; }
  std::string name() const override { return "socketcan:" + iface_; }

 private:
  void write_all(const void* p, std::size_t n) {
    if (::write(fd_, p, n) != static_cast<ssize_t>(n)) throw std::runtime_error(iface_ + ": write: " + std::strerror(errno));
  }

  std::string iface_;
  bool fd_frames_;
  int fd_ = -1;
};

}  // namespace

std::unique_ptr<Port> open_socketcan_port(const std::string& iface, bool fd_frames) {
  return std::make_unique<SocketCanPort>(iface, fd_frames);
}

/// Whether this kernel has CAN and `iface` exists.
bool socketcan_available(const std::string& iface) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return ::if_nametoindex(iface.c_str()) != 0;
}

}  // namespace boogie::bus
