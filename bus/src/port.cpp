#include "boogie/bus/port.hpp"

#include <poll.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <stdexcept>
#include <thread>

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

std::vector<std::string> bus_urls(const std::string& url, const Topology& t) {
  const auto colon = url.find(':');
  const std::string scheme = url.substr(0, colon);
  const std::string name = colon == std::string::npos ? "" : url.substr(colon + 1);
  std::vector<std::string> urls;
  if (scheme == "virtual") {
    for (const BusSpec& b : t.buses) urls.push_back("virtual:" + name + "-" + b.name);
  } else if (t.buses.size() == 1) {
    urls.push_back(url);
  } else {
    std::size_t digits = name.size();
    while (digits > 0 && std::isdigit(static_cast<unsigned char>(name[digits - 1])) != 0) --digits;
    if (digits == name.size()) throw std::runtime_error("--can " + url + ": " + std::to_string(t.buses.size()) + " buses need an interface ending in a number (vcan0 gives vcan0, vcan1, ...)");
    const int first = std::stoi(name.substr(digits));
    for (std::size_t i = 0; i < t.buses.size(); ++i) urls.push_back(scheme + ":" + name.substr(0, digits) + std::to_string(first + static_cast<int>(i)));
  }
  return urls;
}

std::vector<std::unique_ptr<Port>> open_ports(const std::vector<std::string>& urls, const Topology& t, double wait_s) {
  std::vector<std::unique_ptr<Port>> ports;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  for (std::size_t b = 0; b < urls.size(); ++b) {
    const bool fd = t.buses.at(b).kind == BusKind::kFd;
    for (;;) {
      try {
        ports.push_back(open_port(urls[b], fd));
        break;
      } catch (const NoSuchBus&) {
        // Only a virtual bus can appear later (its server starts with the simulator).
        if (urls[b].rfind("virtual:", 0) != 0 || std::chrono::steady_clock::now() >= give_up) throw;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
  }
  return ports;
}

bool wait_any(const std::vector<std::unique_ptr<Port>>& ports, int timeout_ms) {
  std::vector<pollfd> fds;
  for (const auto& p : ports) fds.push_back({p->fd(), POLLIN, 0});
  return ::poll(fds.data(), fds.size(), timeout_ms) > 0;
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
