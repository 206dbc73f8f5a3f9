#include "boogie/fw/linux_firmware.hpp"


#include <algorithm>
#include <chrono>
#include <cmath>

namespace boogie::fw {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kAnnouncePeriod = std::chrono::milliseconds(100);

}  // namespace

LinuxFirmware::LinuxFirmware(const ControlSpec& control, const core::FirmwareNodeConfig& node, const bus::Topology& topology,
                             std::vector<std::unique_ptr<bus::Port>> ports)
    : driver_(control), node_(node), bus_of_id_(bus::bus_by_id(topology)), ports_(std::move(ports)), bursts_(ports_.size()) {
  report_.sent_on_bus.assign(ports_.size(), 0);
  node_.set_bus_count(ports_.size());
}

void LinuxFirmware::send_on_every_bus(const can::Frame& f) {
  for (std::size_t b = 0; b < ports_.size(); ++b) ports_[b]->send(f);
  report_.frames_sent += ports_.size();
  report_.heartbeats_sent += ports_.size();
  for (std::uint64_t& n : report_.sent_on_bus) ++n;
}

void LinuxFirmware::announce() { send_on_every_bus(node_.heartbeat()); }

void LinuxFirmware::read_buses(Poll& result) {
  bus::Received rx;
  for (std::size_t b = 0; b < ports_.size(); ++b) {
    while (ports_[b]->receive(rx, 0)) {
      if (rx.withheld) {  // lock-step under faults: that frame is not coming this tick
        node_.on_withheld(rx.frame.id, b);
        continue;
      }
      if (rx.late) {  // past this tick's deadline: read after the tick
        late_.emplace_back(rx.frame, b);
        continue;
      }
      if (rx.frame.id == can::kIdSync) result.heard_sync = true;
      // The tick the frame belongs to, whichever bus's SYNC was read first: when a bus's SYNC
      // is lost, its frames are still the coming tick's (last_sync_tick() would still be the
      // old one until another bus's SYNC is read, and the order buses are read in is the
      // threads' timing).
      node_.on_frame(rx.frame, b, node_.next_tick());
    }
  }
}

void LinuxFirmware::drain() {
  Poll ignored;
  read_buses(ignored);
  for (const auto& [f, b] : late_) node_.on_frame(f, b, node_.last_sync_tick());
  late_.clear();
}

LinuxFirmware::Poll LinuxFirmware::poll(const TickHook& on_tick) {
  Poll result;
  read_buses(result);
  if (!node_.inputs_accounted()) return result;
  const std::uint32_t tick = node_.begin_tick();
  node_.supervise(tick);
  if (report_.state_changes.empty() ? node_.state() != core::FirmwareState::kOperational
                                    : node_.state() != report_.state_changes.back().state) {
    report_.state_changes.push_back({tick, node_.state()});
  }
  {
    std::lock_guard<std::mutex> lock(input_mutex_);
    if (next_input_) driver_.set_input(*next_input_);
    next_input_.reset();
  }
  const core::TickOutput<double>& out = driver_.tick(tick, node_.sensors(), node_.body());
  if (on_tick) on_tick(tick, out, driver_);  // before the commands go: the plant reads it once they have come
  std::array<double, robot::kNumJoints> tau_Nm = out.tau_Nm;
  if (seam_.torques) seam_.torques(tick, tau_Nm);
  for (double t : tau_Nm) report_.max_abs_controller_torque_Nm = std::max(report_.max_abs_controller_torque_Nm, std::abs(t));
  std::array<can::Frame, robot::kNumLegs> commands = node_.commands(tau_Nm);
  if (seam_.frames) seam_.frames(tick, commands);
  for (auto& burst : bursts_) burst.clear();
  for (const can::Frame& f : commands) bursts_[bus_of_id_[f.id]].push_back(f);
  const bool heartbeat = tick % core::FirmwareNode<double>::kHeartbeatPeriodTicks == 0;
  if (heartbeat) {
    const can::Frame h = node_.heartbeat();
    for (auto& burst : bursts_) burst.push_back(h);
    report_.heartbeats_sent += bursts_.size();
  }
  for (std::size_t b = 0; b < ports_.size(); ++b) {  // each bus's frames in one batch
    ports_[b]->send(bursts_[b].data(), bursts_[b].size());
    report_.frames_sent += bursts_[b].size();
    report_.sent_on_bus[b] += bursts_[b].size();
  }
  for (const auto& [f, b] : late_) node_.on_frame(f, b, node_.last_sync_tick());
  late_.clear();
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
  report_.node = node_.counters();
  report_.state = node_.state();
  return report_;
}

}  // namespace boogie::fw
