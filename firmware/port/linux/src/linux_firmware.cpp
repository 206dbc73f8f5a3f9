#include "boogie/fw/linux_firmware.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace boogie::fw {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kAnnouncePeriod = std::chrono::milliseconds(100);

/// The topology's wiring as the runner needs it: the bus count, and each leg command's bus.
core::BusWiring wiring(const bus::Topology& topology, std::size_t buses) {
  core::BusWiring w;
  w.buses = buses;
  const std::vector<std::size_t> bus_of_id = bus::bus_by_id(topology);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) w.leg_bus[leg] = static_cast<std::uint8_t>(bus_of_id[can::leg_command_id(leg)]);
  return w;
}

}  // namespace

const can::Frame* PortsCan::receive(std::size_t& bus) {
  if (next_ == held_.size()) {
    held_.clear();
    next_ = 0;
    return nullptr;
  }
  const auto& [f, b] = held_[next_++];
  bus = b;
  return &f;
}

LinuxFirmware::LinuxFirmware(const ControlSpec& control, const core::FirmwareNodeConfig& node, const bus::Topology& topology,
                             std::vector<std::unique_ptr<bus::Port>> ports)
    : policy_(control.policy),
      runner_(node, wiring(topology, ports.size()), control_law(control)),
      gate_(ports.size()),
      ports_(std::move(ports)),
      can_(ports_.size()) {
  report_.sent_on_bus.assign(ports_.size(), 0);
}

void LinuxFirmware::flush() {
  for (std::size_t b = 0; b < ports_.size(); ++b) {
    std::vector<can::Frame>& burst = can_.bursts()[b];
    if (burst.empty()) continue;
    ports_[b]->send(burst.data(), burst.size());
    report_.frames_sent += burst.size();
    report_.sent_on_bus[b] += burst.size();
    for (const can::Frame& f : burst) report_.heartbeats_sent += f.id == can::heartbeat_id(can::Node::kFirmware) ? 1U : 0U;
    burst.clear();
  }
  for (const auto& p : ports_) p->flush();  // ports that share a connection: every bus's in one message
}

void LinuxFirmware::announce() {
  runner_.announce(can_);
  flush();
}

void LinuxFirmware::take_held() {
  while (!can_.empty()) runner_.receive(can_);
}

std::size_t LinuxFirmware::read_buses(Poll& result) {
  bus::Received rx;
  std::size_t taken = 0;
  for (std::size_t b = 0; b < ports_.size(); ++b) {
    while (ports_[b]->receive(rx, 0)) {
      ++taken;
      if (rx.withheld) {  // lock-step under faults: that frame is not coming this tick
        gate_.on_withheld(rx.frame.id, b);
        continue;
      }
      if (rx.late) {  // past this tick's deadline: read after the tick
        late_.emplace_back(rx.frame, b);
        continue;
      }
      if (rx.frame.id == can::kIdSync) result.heard_sync = true;
      gate_.on_frame(rx.frame, b);
      can_.hold(rx.frame, b);
    }
  }
  // In the order read: each as a frame of the tick it belongs to, whichever bus's SYNC was read
  // first (when a bus's SYNC is lost, its frames are still the coming tick's).
  take_held();
  return taken;
}

LinuxFirmware::Poll LinuxFirmware::receive() {
  Poll result;
  read_buses(result);
  return result;
}

void LinuxFirmware::drain() {
  Poll ignored;
  // Until a sweep reads nothing: a port that shares its connection may leave a message for the next.
  while (read_buses(ignored) > 0) {
  }
  for (const auto& [f, b] : late_) can_.hold(f, b);
  late_.clear();
  take_held();
}

LinuxFirmware::Poll LinuxFirmware::poll(const TickHook& on_tick) {
  Poll result;
  read_buses(result);
  if (!gate_.accounted(runner_.node().next_tick())) return result;
  {
    std::lock_guard<std::mutex> lock(input_mutex_);
    if (next_input_) runner_.law().set_input(*next_input_);
    next_input_.reset();
  }
  const std::uint32_t tick = runner_.tick(can_);
  gate_.close(tick);
  const core::FirmwareState state = runner_.node().state();
  if (report_.state_changes.empty() ? state != core::FirmwareState::kOperational : state != report_.state_changes.back().state) {
    report_.state_changes.push_back({tick, state});
  }
  const core::TickOutput<double>& out = runner_.output();
  if (on_tick) on_tick(tick, out, runner_.law());  // before the commands go: the plant reads it once they have come
  std::array<double, robot::kNumJoints> tau_Nm = out.tau_Nm;
  if (seam_.torques) seam_.torques(tick, tau_Nm);
  for (double t : tau_Nm) report_.max_abs_controller_torque_Nm = std::max(report_.max_abs_controller_torque_Nm, std::abs(t));
  if (seam_.frames) {  // the six commands, wherever their buses' bursts hold them
    std::array<can::Frame*, robot::kNumLegs> at{};
    std::array<can::Frame, robot::kNumLegs> commands{};
    for (auto& burst : can_.bursts()) {
      for (can::Frame& f : burst) {
        const std::size_t leg = f.id - can::leg_command_id(0);
        if (f.id >= can::leg_command_id(0) && leg < robot::kNumLegs) at[leg] = &f;
      }
    }
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) commands[leg] = *at[leg];
    seam_.frames(tick, commands);
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) *at[leg] = commands[leg];
  }
  flush();
  // Late frames of this tick: the node reads them now, as frames of the next.
  for (const auto& [f, b] : late_) can_.hold(f, b);
  late_.clear();
  take_held();
  result.ticked = true;
  return result;
}

RunEnd LinuxFirmware::run(const std::atomic<bool>& stop, double idle_s, const TickHook& on_tick) {
  bool synced = false;
  Clock::time_point last_sync{};
  Clock::time_point next_announce = Clock::now();
  const auto idle = std::chrono::duration<double>(idle_s);
  try {
    while (!stop) {
      if (!synced && Clock::now() >= next_announce) {  // until the time master ticks: "here I am"
        announce();
        next_announce += kAnnouncePeriod;
      }
      if (!bus::wait_any(ports_, synced ? 50 : 10)) {
        if (synced && idle_s > 0 && Clock::now() - last_sync > idle) return RunEnd::kIdle;
        continue;
      }
      if (poll(on_tick).heard_sync) {
        synced = true;
        last_sync = Clock::now();
      }
    }
  } catch (const bus::BusClosed&) {
    return RunEnd::kBusClosed;
  }
  return RunEnd::kStopped;
}

void LinuxFirmware::set_input(const core::CpgInput<double>& input) {
  std::lock_guard<std::mutex> lock(input_mutex_);
  next_input_ = input;
}

FirmwareReport LinuxFirmware::report() {
  report_.node = runner_.node().counters();
  report_.state = runner_.node().state();
  return report_;
}

}  // namespace boogie::fw
