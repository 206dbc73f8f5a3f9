#include "boogie/bus/port.hpp"

#include <algorithm>
#include <charconv>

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
/// Ports on the virtual buses `names` (one server's, in its order) over one group connection,
/// `fd_frames[i]` for bus i; throws NoSuchBus if no server serves them as a group.
std::vector<std::unique_ptr<Port>> open_virtual_group(const std::vector<std::string>& names, const std::vector<bool>& fd_frames);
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
  // Virtual buses one server serves together: one connection for all (one message a tick each way).
  const bool all_virtual = urls.size() > 1 && std::all_of(urls.begin(), urls.end(), [](const std::string& u) { return u.rfind("virtual:", 0) == 0; });
  if (all_virtual) {
    std::vector<std::string> names;
    std::vector<bool> fd;
    for (std::size_t b = 0; b < urls.size(); ++b) {
      names.push_back(urls[b].substr(8));
      fd.push_back(t.buses.at(b).kind == BusKind::kFd);
    }
    for (;;) {
      try {
        return open_virtual_group(names, fd);
      } catch (const NoSuchBus&) {
        try {  // served one by one (or not yet): the ports one by one, as below
          for (std::size_t b = 0; b < urls.size(); ++b) ports.push_back(open_port(urls[b], fd[b]));
          return ports;
        } catch (const NoSuchBus&) {
          ports.clear();
          if (std::chrono::steady_clock::now() >= give_up) throw;
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      }
    }
  }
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
  for (const auto& p : ports) {
    p->flush();
    if (p->holds_frames()) return true;
  }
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

std::size_t format_candump_line(char* out, const can::Frame& f, std::uint64_t t_ns, std::string_view iface) {
  // By hand with std::to_chars, not snprintf: a walk's logs hold a million lines, and snprintf's
  // parsing of the format was most of what writing them cost (docs/ARCHITECTURE.md, "Performance").
  char* p = out;
  const auto padded = [&](std::uint64_t v, int width) {
    char digits[20];
    const auto [end, ec] = std::to_chars(digits, digits + sizeof digits, v);
    for (auto n = end - digits; n < width; ++n) *p++ = '0';
    p = std::copy(digits, end, p);
  };
  *p++ = '(';
  padded(t_ns / 1'000'000'000ULL, 10);
  *p++ = '.';
  padded((t_ns / 1000ULL) % 1'000'000ULL, 6);
  *p++ = ')';
  *p++ = ' ';
  p = std::copy(iface.begin(), iface.end(), p);
  *p++ = ' ';
  static constexpr char kHex[] = "0123456789ABCDEF";
  if (f.id > 0xFFF) {  // never a standard id; as %03X prints it
    const auto [end, ec] = std::to_chars(p, p + 8, f.id, 16);
    for (char* c = p; c < end; ++c) *c = static_cast<char>(*c >= 'a' ? *c - 'a' + 'A' : *c);
    p = end;
  } else {
    *p++ = kHex[(f.id >> 8) & 0xF];
    *p++ = kHex[(f.id >> 4) & 0xF];
    *p++ = kHex[f.id & 0xF];
  }
  *p++ = '#';
  if (f.fd) {
    *p++ = '#';
    *p++ = '1';
  }
  const std::size_t n = f.len < f.data.size() ? f.len : f.data.size();
  for (std::size_t i = 0; i < n; ++i) {
    *p++ = kHex[f.data[i] >> 4];
    *p++ = kHex[f.data[i] & 0xF];
  }
  *p++ = '\n';
  return static_cast<std::size_t>(p - out);
}

std::string candump_line(const can::Frame& f, std::uint64_t t_ns, const std::string& iface) {
  std::string line(kMaxCandumpLineHead + iface.size() + 2 * can::kFdMaxData, '\0');
  line.resize(format_candump_line(line.data(), f, t_ns, iface));
  return line;
}

}  // namespace boogie::bus
