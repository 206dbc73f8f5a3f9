#include "links.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "boogie/bus/port.hpp"
#include "boogie/bus/virtual_bus.hpp"
#include "boogie/common/can/quantize.hpp"
#include "boogie/core/firmware_node.hpp"
#include "boogie/nodes/plant_nodes.hpp"
#include "driver.hpp"

namespace boogie::walk {

namespace {

/// The wire's rounding of what the servos report and of what the firmware commands.
double wire_angle(double q) { return can::dequantize(can::quantize<std::int16_t>(q, can::kAngleLsb_rad), can::kAngleLsb_rad); }
double wire_rate(double qd) { return can::dequantize(can::quantize<std::int16_t>(qd, can::kRateLsb_rad_s), can::kRateLsb_rad_s); }
double wire_torque(double tau) { return can::dequantize(can::torque_command(tau), can::kTorqueLsb_Nm); }

class InprocLink final : public Link {
 public:
  explicit InprocLink(const WalkSpec& spec) : driver_(spec) {}
  const plant::JointArray& exchange(std::uint32_t, const plant::SensorReadings& r) override {
    core::JointSensors<double> s;
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      s.q_rad[i] = wire_angle(r.q_rad[i]);
      s.qd_rad_s[i] = wire_rate(r.qd_rad_s[i]);
    }
    const auto& out = driver_.tick(s);
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      tau_[i] = wire_torque(out.tau_Nm[i]);
      targets_[i] = out.q_ref_rad[i];
    }
    return tau_;
  }
  const plant::JointArray& targets() const override { return targets_; }
  plant::JointArray initial_targets() const override {
    plant::JointArray q{};
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) q[i] = driver_.output().q_ref_rad[i];
    return q;
  }

 private:
  Driver driver_;
  plant::JointArray tau_{};
  plant::JointArray targets_{};
};

/// The URLs of the topology's buses from one --can URL: "virtual:NAME" gives NAME-<bus>;
/// "socketcan:vcan0" gives vcan0, vcan1, ... (a single bus takes the name as it is).
std::vector<std::string> bus_urls(const std::string& url, const bus::Topology& t) {
  const auto colon = url.find(':');
  const std::string scheme = url.substr(0, colon);
  const std::string name = colon == std::string::npos ? "" : url.substr(colon + 1);
  std::vector<std::string> urls;
  if (scheme == "virtual") {
    for (const bus::BusSpec& b : t.buses) urls.push_back("virtual:" + name + "-" + b.name);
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

/// Waits until a frame is readable on any of `ports`; false on timeout.
bool wait_any(const std::vector<std::unique_ptr<bus::Port>>& ports, int timeout_ms) {
  std::vector<pollfd> fds;
  for (const auto& p : ports) fds.push_back({p->fd(), POLLIN, 0});
  return ::poll(fds.data(), fds.size(), timeout_ms) > 0;
}

class BusLink final : public Link {
 public:
  explicit BusLink(const WalkSpec& spec)
      : spec_(spec), driver_for_pose_(spec), nodes_(spec.bus.topology, spec.bus.nodes) {
    const std::string url = spec.bus.can_url.empty() ? "virtual:walk-" + std::to_string(::getpid()) : spec.bus.can_url;
    const std::vector<std::string> urls = bus_urls(url, spec.bus.topology);
    const bool virtual_bus = url.rfind("virtual:", 0) == 0;
    path_ = virtual_bus ? "virtual" : "socketcan";
    const auto period_ns = static_cast<std::uint64_t>(1e9 / spec.control.rate_hz + 0.5);
    for (std::size_t b = 0; b < urls.size(); ++b) {
      if (virtual_bus) {
        servers_.push_back(std::make_unique<bus::VirtualBusServer>(urls[b].substr(8), spec.bus.topology.buses[b],
                                                                   bus::BusClock::kVirtual, period_ns));
      }
      const bool fd = spec.bus.topology.buses[b].kind == bus::BusKind::kFd;
      sim_ports_.push_back(bus::open_port(urls[b], fd));
      fw_ports_.push_back(bus::open_port(urls[b], fd));
    }
    firmware_ = std::thread([this] { run_firmware(); });
  }

  ~BusLink() override {
    stop_ = true;
    if (firmware_.joinable()) firmware_.join();
  }

  const plant::JointArray& exchange(std::uint32_t tick, const plant::SensorReadings& r) override {
    frames_.clear();
    nodes_.emit(tick, r, frames_);
    for (const nodes::BusFrame& bf : frames_) {
      sim_ports_[bf.first]->send(bf.second);
      ++frames_sent_;
    }
    // Lock-step: the plant waits for this tick's commands from every leg.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    bus::Received rx;
    while (!nodes_.commands_complete()) {
      if (firmware_failed_) std::rethrow_exception(firmware_error_);
      if (std::chrono::steady_clock::now() > deadline) throw std::runtime_error("the firmware did not answer tick " + std::to_string(tick) + " within 10 s");
      if (!wait_any(sim_ports_, 100)) continue;
      for (auto& p : sim_ports_) {
        while (p->receive(rx, 0)) {
          nodes_.on_frame(rx.frame, tick);
          ++frames_received_;
        }
      }
    }
    ++ticks_;
    tau_ = nodes_.torques(tick);
    {
      std::lock_guard<std::mutex> lock(targets_mutex_);
      targets_ = fw_targets_;
    }
    return tau_;
  }

  const plant::JointArray& targets() const override { return targets_; }
  plant::JointArray initial_targets() const override {
    plant::JointArray q{};
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) q[i] = driver_for_pose_.output().q_ref_rad[i];
    return q;
  }

  void report(WalkSummary& s) override {
    stop_ = true;
    if (firmware_.joinable()) firmware_.join();
    BusReport b;
    b.path = path_;
    b.frames_sent_by_plant = frames_sent_;
    b.frames_received_by_plant = frames_received_;
    b.frames_sent_by_firmware = fw_frames_sent_;
    const core::FirmwareNodeCounters& fc = fw_counters_;
    b.firmware_frames = fc.frames;
    b.firmware_unexpected = fc.unexpected;
    b.firmware_rejected = fc.rejected;
    b.safe_entries = fc.safe_entries;
    b.feedback_e2e = fc.feedback_e2e;
    const nodes::PlantNodesCounters& pc = nodes_.counters();
    b.plant_unexpected = pc.unexpected;
    b.plant_rejected = pc.rejected;
    b.servo_timeout_leg_ticks = pc.timeout_ticks;
    b.command_e2e = pc.command_e2e;
    for (std::size_t i = 0; i < servers_.size(); ++i) {
      const bus::VirtualBusStats st = servers_[i]->stats();
      // Load over the walk's time: busy bus time over the ticks that ran.
      const double span_s = static_cast<double>(ticks_) / spec_.control.rate_hz;
      b.buses.push_back({spec_.bus.topology.buses[i].name, st.frames, span_s > 0 ? static_cast<double>(st.busy_ns) * 1e-9 / span_s : 0.0});
    }
    s.bus = b;
  }

 private:
  void run_firmware() {
    try {
      Driver driver(spec_);
      core::FirmwareNode<double> node(spec_.bus.firmware);
      bus::Received rx;
      while (!stop_) {
        if (!wait_any(fw_ports_, 50)) continue;
        for (std::size_t b = 0; b < fw_ports_.size(); ++b) {
          while (fw_ports_[b]->receive(rx, 0)) node.on_frame(rx.frame, b, node.last_sync_tick());
        }
        if (!node.feedback_complete()) continue;
        node.supervise(node.last_sync_tick());
        const auto& out = driver.tick(node.sensors());
        const auto& commands = node.commands(out.tau_Nm);
        {
          std::lock_guard<std::mutex> lock(targets_mutex_);
          for (std::size_t i = 0; i < robot::kNumJoints; ++i) fw_targets_[i] = out.q_ref_rad[i];
        }
        for (const can::Frame& f : commands) {
          fw_ports_[nodes_.bus_of(f.id)]->send(f);
          ++fw_frames_sent_;
        }
      }
      fw_counters_ = node.counters();
    } catch (...) {
      firmware_error_ = std::current_exception();
      firmware_failed_ = true;
    }
  }

  WalkSpec spec_;
  std::string path_;
  Driver driver_for_pose_;
  nodes::PlantNodes nodes_;
  std::vector<std::unique_ptr<bus::VirtualBusServer>> servers_;
  std::vector<std::unique_ptr<bus::Port>> sim_ports_;
  std::vector<std::unique_ptr<bus::Port>> fw_ports_;
  std::vector<nodes::BusFrame> frames_;
  std::thread firmware_;
  std::atomic<bool> stop_{false};
  std::exception_ptr firmware_error_;  // set by the firmware thread before firmware_failed_
  std::atomic<bool> firmware_failed_{false};
  std::mutex targets_mutex_;
  plant::JointArray fw_targets_{};
  plant::JointArray targets_{};
  plant::JointArray tau_{};
  std::uint64_t frames_sent_ = 0;
  std::uint64_t frames_received_ = 0;
  std::uint64_t fw_frames_sent_ = 0;
  core::FirmwareNodeCounters fw_counters_{};
  std::uint64_t ticks_ = 0;
};

}  // namespace

std::unique_ptr<Link> make_link(const WalkSpec& spec) {
  if (spec.bus.path == BusPath::kInproc) return std::make_unique<InprocLink>(spec);
  return std::make_unique<BusLink>(spec);
}

}  // namespace boogie::walk
