#include "boogie/bus/port.hpp"

#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace boogie::bus {

std::unique_ptr<Port> open_socketcan_port(const std::string& iface, bool fd_frames);
std::unique_ptr<Port> open_virtual_port(const std::string& name, bool fd_frames);
bool socketcan_available(const std::string& iface);

namespace {

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 40) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<Port> open_port(const std::string& url, bool fd_frames) {
  const auto colon = url.find(':');
  const std::string scheme = url.substr(0, colon);
  const std::string rest = colon == std::string::npos ? std::string() : url.substr(colon + 1);
  if (colon == std::string::npos || (scheme != "socketcan" && scheme != "virtual")) {
    throw std::runtime_error("bad --can '" + url + "': expected socketcan:IFACE or virtual:NAME");
  }
  if (!valid_name(rest)) throw std::runtime_error("bad --can '" + url + "': the name after ':' must be 1-40 of [A-Za-z0-9._-]");
  return scheme == "socketcan" ? open_socketcan_port(rest, fd_frames) : open_virtual_port(rest, fd_frames);
}

std::string default_can_url() { return socketcan_available("vcan0") ? "socketcan:vcan0" : "virtual:boogie"; }

std::uint64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ULL + static_cast<std::uint64_t>(ts.tv_nsec);
}

std::string candump_line(const can::Frame& f, std::uint64_t t_ns, const std::string& iface) {
  char head[64];
  std::snprintf(head, sizeof head, "(%010llu.%06llu) %s %03X#%s", static_cast<unsigned long long>(t_ns / 1'000'000'000ULL),
                static_cast<unsigned long long>((t_ns / 1000ULL) % 1'000'000ULL), iface.c_str(), f.id, f.fd ? "#1" : "");
  std::string line = head;
  static const char* kHex = "0123456789ABCDEF";
  for (std::size_t i = 0; i < f.len; ++i) {
    line += kHex[f.data[i] >> 4];
    line += kHex[f.data[i] & 0xF];
  }
  line += '\n';
  return line;
}

}  // namespace boogie::bus
