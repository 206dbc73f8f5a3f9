// A candump logger for buses that do not log themselves (SocketCAN; the virtual and local buses
// write their own logs): a node on every bus, in its own thread, writing what it hears.
#pragma once

#include <atomic>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "boogie/bus/port.hpp"
#include "boogie/bus/topology.hpp"

namespace boogie::walk {

/// Writes every frame it hears on each bus to that bus's candump log (SocketCAN; a virtual bus
/// logs what it carries itself).
class BusLogger {
 public:
  BusLogger(const std::string& dir, const std::vector<std::string>& urls, const bus::Topology& t) {
    for (std::size_t b = 0; b < urls.size(); ++b) {
      const bool fd = t.buses[b].kind == bus::BusKind::kFd;
      ports_.push_back(bus::open_port(urls[b], fd));
      const std::string iface = urls[b].rfind("socketcan:", 0) == 0 ? urls[b].substr(10) : t.buses[b].name;
      ifaces_.push_back(iface);
      paths_.push_back(dir + "/" + t.buses[b].name + ".log");
      files_.emplace_back(paths_.back() + ".tmp", std::ios::binary | std::ios::trunc);
      if (!files_.back()) throw std::runtime_error("cannot write " + paths_.back() + ".tmp");
    }
    counts_.assign(urls.size(), 0);
    thread_ = std::thread([this] { run(); });
  }

  /// Stops once nothing more has come for 0.5 s, then renames the logs into place; returns the
  /// frames logged on each bus.
  std::vector<std::uint64_t> finish() {
    finishing_ = true;
    thread_.join();
    for (std::size_t b = 0; b < files_.size(); ++b) {
      files_[b].close();
      std::filesystem::rename(paths_[b] + ".tmp", paths_[b]);
    }
    return counts_;
  }

  ~BusLogger() {  // a walk that failed: leave no half-written log behind
    if (thread_.joinable()) {
      finishing_ = true;
      thread_.join();
      for (std::size_t b = 0; b < files_.size(); ++b) {
        files_[b].close();
        std::error_code ec;
        std::filesystem::remove(paths_[b] + ".tmp", ec);
      }
    }
  }

 private:
  void run() {
    bus::Received r;
    auto idle_since = std::chrono::steady_clock::now();
    for (;;) {
      bool any = false;
      for (std::size_t b = 0; b < ports_.size(); ++b) {
        while (ports_[b]->receive(r, 0)) {
          any = true;
          if (r.withheld) continue;  // a proxy's notice, no frame
          files_[b] << bus::candump_line(r.frame, r.t_ns, ifaces_[b]);
          ++counts_[b];
        }
      }
      if (any) idle_since = std::chrono::steady_clock::now();
      if (finishing_ && std::chrono::steady_clock::now() - idle_since > std::chrono::milliseconds(500)) return;
      if (!any) bus::wait_any(ports_, 20);
    }
  }

  std::vector<std::unique_ptr<bus::Port>> ports_;
  std::vector<std::string> ifaces_;
  std::vector<std::string> paths_;
  std::vector<std::ofstream> files_;
  std::vector<std::uint64_t> counts_;
  std::atomic<bool> finishing_{false};
  std::thread thread_;
};

}  // namespace boogie::walk
