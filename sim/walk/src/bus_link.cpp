#include "links.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <ctime>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "boogie/bus/local_bus.hpp"
#include "boogie/bus/port.hpp"
#include "boogie/bus/proxy.hpp"
#include "boogie/bus/virtual_bus.hpp"
#include "boogie/common/can/quantize.hpp"
#include "boogie/host/host_node.hpp"
#include "boogie/nodes/plant_nodes.hpp"
#include "boogie/fw/control.hpp"
#include "boogie/fw/linux_firmware.hpp"
#include "bus_logger.hpp"
#include "command_latency.hpp"
#include "node_thread.hpp"

namespace boogie::walk {

namespace {

nodes::PlantNodesConfig nodes_config(const BusSetup& bus) {
  nodes::PlantNodesConfig c = bus.nodes;
  c.servo_stop = bus.faults.servo_stop;
  return c;
}

void sleep_until_ns(std::uint64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / 1'000'000'000ULL), static_cast<long>(t_ns % 1'000'000'000ULL)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}


class BusLink final : public Link {
 public:
  explicit BusLink(const WalkSpec& spec)
      : spec_(spec), period_ns_(static_cast<std::uint64_t>(1e9 / spec.control.rate_hz + 0.5)), nodes_(spec.bus.topology, nodes_config(spec.bus)) {
    const bool proxied = !spec.bus.firmware_can_url.empty();
    if (proxied && spec.bus.real_time) throw std::invalid_argument("the firmware behind a proxy runs in lock-step only");
    if (spec.bus.faults.any() && (spec.bus.real_time || (!proxied && spec.bus.can_url.rfind("socketcan:", 0) == 0))) {
      throw std::invalid_argument("fault injection runs in lock-step, on the virtual bus or through a proxy (not with real time or on SocketCAN alone)");
    }
    if (spec.bus.can_url == kLocalBusUrl) {
      open_local_bus();
      return;
    }
    const std::string url = spec.bus.can_url.empty() ? "virtual:walk-" + std::to_string(::getpid()) : spec.bus.can_url;
    const std::vector<std::string> urls = bus::bus_urls(url, spec.bus.topology);
    const bool virtual_bus = url.rfind("virtual:", 0) == 0;
    path_ = virtual_bus ? "virtual" : "socketcan";
    // With a proxy, it injects the faults and the buses carry what they are given.
    // In lock-step the walk's thread serves its buses while it waits for their frames (pump()):
    // a tick's frames then cross no thread of this process. Real time needs the bus's own clock.
    server_ = serve_if_virtual(urls, proxied ? bus::FaultPlan{} : spec.bus.faults,
                               spec.bus.real_time ? bus::Serving::kOwnThread : bus::Serving::kCaller);
    sim_ports_ = bus::open_ports(urls, spec.bus.topology);
    std::vector<std::string> firmware_urls = urls;
    if (proxied) {
      if (spec.bus.firmware_can_url == url) throw std::invalid_argument("the firmware's buses behind the proxy must differ from the plant's");
      firmware_urls = bus::bus_urls(spec.bus.firmware_can_url, spec.bus.topology);
      firmware_server_ = serve_if_virtual(firmware_urls, {}, bus::Serving::kOwnThread);
      proxy_ = std::make_unique<bus::FaultProxy>(bus::open_ports(firmware_urls, spec.bus.topology), bus::open_ports(urls, spec.bus.topology),
                                                 spec.bus.topology.buses, period_ns_, spec.bus.faults);
      proxy_thread_.start([this](const std::atomic<bool>& stop) { proxy_->run(stop); });
    }
    if (spec.bus.log_dir) {
      if (virtual_bus) {  // the bus logs what it carries: no extra node to wake for every frame
        for (std::size_t b = 0; b < urls.size(); ++b) {
          server_->log_to(b, *spec.bus.log_dir + "/" + spec.bus.topology.buses[b].name + ".log", spec.bus.topology.buses[b].name);
        }
      } else {
        logger_ = std::make_unique<BusLogger>(*spec.bus.log_dir, urls, spec.bus.topology);
      }
    }
    sent_on_bus_.assign(urls.size(), 0);
    if (spec.bus.firmware_in_process) {
      make_firmware(bus::open_ports(firmware_urls, spec.bus.topology));
      firmware_thread_.start([this](const std::atomic<bool>& stop) { firmware_->run(stop, 0.0, on_firmware_tick_); });
    } else {
      // The robot is placed in the pose the firmware's controller starts from: the same options
      // give the same pose here. The firmware's targets are not on the wire: NaN in the trace.
      const core::ControlLaw<double> law = fw::control_law(control_spec(spec));
      for (std::size_t i = 0; i < robot::kNumJoints; ++i) initial_targets_[i] = law.output().q_ref_rad[i];
      targets_.fill(std::numeric_limits<double>::quiet_NaN());
      fw_targets_ = targets_;
    }
  }

  ~BusLink() override {  // the threads end before the nodes they run
    firmware_thread_.stop();
    proxy_thread_.stop();
  }

  /// The in-process bus (bus/local_bus.hpp): the firmware's node is driven from this thread.
  void open_local_bus() {
    if (spec_.bus.real_time || spec_.bus.faults.any() || !spec_.bus.firmware_can_url.empty() || !spec_.bus.firmware_in_process) {
      throw std::invalid_argument("the local bus runs lock-step with the firmware in this process, without faults or a proxy");
    }
    path_ = "local";
    const std::vector<bus::BusSpec>& buses = spec_.bus.topology.buses;
    local_ = std::make_unique<bus::LocalBus>(buses, period_ns_);
    std::vector<std::unique_ptr<bus::Port>> firmware_ports;
    for (std::size_t b = 0; b < buses.size(); ++b) {
      sim_ports_.push_back(local_->attach(b));
      firmware_ports.push_back(local_->attach(b));
      if (spec_.bus.log_dir) local_->log_to(b, *spec_.bus.log_dir + "/" + buses[b].name + ".log", buses[b].name);
    }
    sent_on_bus_.assign(buses.size(), 0);
    make_firmware(std::move(firmware_ports));
  }

  /// The firmware's Linux port in this process, on `ports`; the robot starts in its controller's pose.
  void make_firmware(std::vector<std::unique_ptr<bus::Port>> ports) {
    firmware_ = std::make_unique<fw::LinuxFirmware>(control_spec(spec_), spec_.bus.firmware, spec_.bus.topology, std::move(ports));
    firmware_->set_test_seam(spec_.bus.firmware_test_seam);
    const auto& q0 = firmware_->output().q_ref_rad;
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) initial_targets_[i] = q0[i];
  }

  FirmwareView firmware_view(std::uint32_t tick, const plant::SensorReadings& r) override {
    if (!local_) throw std::logic_error("walk: the firmware's view is known on the local bus only (the firmware here, in the walk's thread)");
    if (sent_ahead_ != tick) {
      if (!firmware_heard_) wait_for_firmware();
      send_tick(tick, r);
      firmware_->receive();
      sent_ahead_ = tick;
    }
    return {firmware_->node().sensors(), firmware_->node().body(), firmware_->law().modes().command()};
  }

  const plant::JointArray& exchange(std::uint32_t tick, const plant::SensorReadings& r) override {
    if (!firmware_heard_) wait_for_firmware();
    if (spec_.bus.real_time) {  // the tick starts on the wall clock
      if (tick == 0) t0_ns_ = bus::monotonic_ns() + 10 * period_ns_;
      sleep_until_ns(t0_ns_ + tick * period_ns_);
    }
    const std::uint64_t tick_start_ns = spec_.bus.real_time ? bus::monotonic_ns() : 0;
    if (sent_ahead_ != tick) send_tick(tick, r);
    sent_ahead_.reset();
    // Lock-step: the plant waits for this tick's commands from every leg. Real time: until the
    // next tick starts; what has not come by then is a deadline miss (the servos keep their last
    // valid command until it times out).
    // The firmware always has a whole period from its SYNC: a tick the plant started late (the
    // simulation behind the wall clock) moves the deadline too. One started after its own
    // deadline is the plant's overrun, not the firmware's miss.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    const std::uint64_t scheduled_deadline_ns = t0_ns_ + (static_cast<std::uint64_t>(tick) + 1) * period_ns_;
    const std::uint64_t deadline_ns = std::max(scheduled_deadline_ns, tick_start_ns + period_ns_);
    if (spec_.bus.real_time && tick_start_ns >= scheduled_deadline_ns) ++plant_overruns_;
    if (spec_.bus.real_time) latency_.start(tick, tick_start_ns);
    bus::Received rx;
    const auto all_answered = [&] { return spec_.bus.real_time ? nodes_.commands_complete(tick) : nodes_.commands_accounted(tick); };
    while (!all_answered()) {
      firmware_thread_.rethrow();
      proxy_thread_.rethrow();
      if (spec_.bus.real_time) {
        const std::uint64_t now = bus::monotonic_ns();
        if (now >= deadline_ns) {
          ++deadline_misses_;
          break;
        }
        const int wait_ms = static_cast<int>((deadline_ns - now + 999'999) / 1'000'000);
        if (!bus::wait_any(sim_ports_, wait_ms)) continue;
      } else if (local_) {  // the firmware's node runs here, on what the plant just sent
        if (!firmware_->poll().ticked) throw std::runtime_error("the firmware did not answer tick " + std::to_string(tick));
      } else {
        if (std::chrono::steady_clock::now() > give_up) throw std::runtime_error("the firmware did not answer tick " + std::to_string(tick) + " within 10 s");
        if (!wait_for_frames(100)) continue;
      }
      for (std::size_t b = 0; b < sim_ports_.size(); ++b) {
        while (sim_ports_[b]->receive(rx, 0)) {
          if (rx.withheld) {  // lock-step under faults: that command is not coming this tick
            nodes_.on_withheld(rx.frame.id, b);
            continue;
          }
          if (rx.late) {  // past this tick's deadline: heard after the servos applied the tick's torques
            late_.emplace_back(rx.frame, b);
            continue;
          }
          nodes_.on_frame(rx.frame, tick, b);
          host_heard_ = host_heard_ || rx.frame.id == can::kIdHostMotion;
          ++frames_received_;
          if (spec_.bus.real_time) latency_.heard(rx.frame, rx.t_ns);
        }
      }
    }

    ++ticks_;
    tau_ = nodes_.torques(tick);
    for (const auto& [f, b] : late_) nodes_.on_frame(f, tick, b);
    late_.clear();
    if (local_) {  // the firmware ran in this thread: read it directly
      for (std::size_t i = 0; i < robot::kNumJoints; ++i) targets_[i] = firmware_->output().q_ref_rad[i];
    } else {
      std::lock_guard<std::mutex> lock(targets_mutex_);
      targets_ = fw_targets_;
      control_ = fw_control_;
    }
    return tau_;
  }

  void set_input(const core::CpgInput<double>& input) override {
    // Applied by the firmware (its thread, or this one on the local bus) at the tick whose SYNC
    // goes out next, on every path alike. A firmware process takes its input over the bus, not from here.
    if (!firmware_) throw std::runtime_error("a CPG input (a policy) needs the firmware in this process: use boogie walk");
    firmware_->set_input(input);
  }
  void set_host_command(const host::HostCommand& command) override { host_command_ = command; }
  bool host_heard() const override { return host_heard_; }
  const plant::JointArray& targets() const override { return targets_; }
  std::optional<fw::ControlState> control() const override {
    if (local_) return fw::control_state(firmware_->law());
    return control_;
  }
  plant::JointArray initial_targets() const override { return initial_targets_; }

  void report(WalkSummary& s) override {
    firmware_thread_.stop();
    settle_buses();
    // What the buses carried in the last tick after each side had what it waited for (a
    // duplicate, a corrupted copy, a heartbeat): read and checked as the next tick would have.
    if (firmware_) firmware_->drain();
    drain_plant_ports();
    BusReport b;
    b.path = path_;
    b.real_time = spec_.bus.real_time;
    b.deadline_misses = deadline_misses_;
    b.plant_overruns = plant_overruns_;
    latency_.report(b);
    if (firmware_) {
      b.firmware = firmware_->report();
      s.max_abs_controller_torque_Nm = b.firmware->max_abs_controller_torque_Nm;
    }
    b.frames_sent_by_plant = frames_sent_;
    b.frames_received_by_plant = frames_received_;
    const nodes::PlantNodesCounters& pc = nodes_.counters();
    b.plant_unexpected = pc.unexpected;
    b.plant_rejected = pc.rejected;
    b.servo_timeout_leg_ticks = pc.timeout_ticks;
    b.command_e2e = pc.command_e2e;
    s.max_abs_command_torque_Nm = can::dequantize(pc.max_abs_command_counts, can::kTorqueLsb_Nm);
    b.plant_e2e = pc.e2e;
    std::vector<std::uint64_t> logged = logger_ ? logger_->finish() : std::vector<std::uint64_t>{};
    logger_.reset();
    b.proxy = proxy_ != nullptr;
    if (local_) {
      for (std::size_t i = 0; i < local_->size(); ++i) logged.push_back(local_->close_log(i));
    }
    const std::size_t served = server_ ? server_->size() : 0;
    if (spec_.bus.log_dir) {
      for (std::size_t i = 0; i < served; ++i) logged.push_back(server_->close_log(i));
    }
    const double span_s = static_cast<double>(ticks_) / spec_.control.rate_hz;
    for (std::size_t i = 0; i < spec_.bus.topology.buses.size(); ++i) {
      BusReport::Bus x;
      x.name = spec_.bus.topology.buses[i].name;
      x.logged = i < logged.size() ? logged[i] : 0;
      if (i < served || local_) {  // the virtual or local bus counts and times what it carried
        const bus::VirtualBusStats st = local_ ? local_->stats(i) : server_->stats(i);
        x.frames = st.frames;
        x.load = span_s > 0 ? static_cast<double>(st.busy_ns) * 1e-9 / span_s : 0.0;
        x.frames_by_id = st.frames_by_id;
      } else {
        x.frames = x.logged;  // SocketCAN: what the logger heard
      }
      x.faults = proxy_ ? proxy_->counters(i) : i < served ? server_->fault_counters(i) : bus::FaultCounters{};
      b.buses.push_back(x);
    }
    s.bus = b;
  }

 private:
  /// This thread serves the plant's virtual buses (lock-step).
  bool pumped() const { return server_ != nullptr && !server_->has_own_thread(); }
  /// Up to `timeout_ms` for frames on the plant's ports: the buses served meanwhile when this
  /// thread serves them (then true: whatever came is on the ports), else a wait on the ports.
  bool wait_for_frames(int timeout_ms) {
    if (!pumped()) return bus::wait_any(sim_ports_, timeout_ms);
    for (const auto& p : sim_ports_) {
      p->flush();
      if (p->holds_frames()) return true;  // taken off the socket with another bus's: read it first
    }
    server_->pump(timeout_ms);
    return true;
  }

  /// Tick `tick`'s frames carrying `r`, from the plant's nodes, each bus's in one batch.
  void send_tick(std::uint32_t tick, const plant::SensorReadings& r) {
    frames_.clear();
    nodes_.emit(tick, r, frames_);
    if (host_command_) {
      host_frames_.clear();
      host_node_.emit(tick, *host_command_, host_frames_);
      for (const can::Frame& f : host_frames_) frames_.emplace_back(host_bus_, f);
    }
    for (std::size_t b = 0; b < sim_ports_.size(); ++b) {
      burst_.clear();
      for (const nodes::BusFrame& bf : frames_) {
        if (bf.first == b) burst_.push_back(bf.second);
      }
      sim_ports_[b]->send(burst_.data(), burst_.size());
      frames_sent_ += burst_.size();
      sent_on_bus_[b] += burst_.size();
    }
    for (const auto& p : sim_ports_) p->flush();  // ports that share a connection: every bus's in one message
  }

  /// Before the first tick: the firmware's heartbeat on every bus says it is there to answer.
  void wait_for_firmware() {
    firmware_heard_ = true;
    std::vector<bool> heard(sim_ports_.size(), false);
    const double wait_s = firmware_ ? 10.0 : spec_.bus.firmware_wait_s;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
    bus::Received rx;
    const auto all = [&] { return std::all_of(heard.begin(), heard.end(), [](bool h) { return h; }); };
    if (local_) firmware_->announce();  // here at once: no thread to announce it
    while (!all()) {
      firmware_thread_.rethrow();
      proxy_thread_.rethrow();
      if (std::chrono::steady_clock::now() > give_up) {
        const std::size_t missing = static_cast<std::size_t>(std::find(heard.begin(), heard.end(), false) - heard.begin());
        char within[32];
        std::snprintf(within, sizeof within, "%g s", wait_s);
        throw std::runtime_error("no firmware heartbeat on " + sim_ports_[missing]->name() + " within " + within +
                                 ": start `boogie fw` with the same --can and --topology");
      }
      if (!local_ && !wait_for_frames(20)) continue;
      for (std::size_t b = 0; b < sim_ports_.size(); ++b) {
        while (sim_ports_[b]->receive(rx, 0)) {
          if (rx.withheld) continue;
          nodes_.on_frame(rx.frame, 0, b);
          ++frames_received_;
          if (rx.frame.id == can::heartbeat_id(can::Node::kFirmware)) heard[b] = true;
        }
      }
    }
  }

  /// The lock-step (or real-time) virtual buses of `urls` when they are virtual, else none.
  std::unique_ptr<bus::VirtualBusServer> serve_if_virtual(const std::vector<std::string>& urls, const bus::FaultPlan& faults,
                                                          bus::Serving serving) const {
    if (urls.front().rfind("virtual:", 0) != 0) return nullptr;
    std::vector<std::string> names;
    for (const std::string& u : urls) names.push_back(u.substr(8));
    return std::make_unique<bus::VirtualBusServer>(names, spec_.bus.topology.buses,
                                                   spec_.bus.real_time ? bus::BusClock::kRealTime : bus::BusClock::kVirtual,
                                                   spec_.bus.real_time ? 0 : period_ns_, faults, serving);
  }

  /// Waits (at most 5 s) until each virtual bus has carried and handed on every frame sent on
  /// it: by the plant, by the firmware here (exactly what it counted) and by the proxy (what it
  /// put on each segment, once it has taken all both sides sent). A firmware process's frames
  /// are not counted here: its buses are waited on until nothing is left queued.
  void settle_buses() {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    const auto wait_for = [&](const auto& done) {
      while (!done() && !proxy_thread_.failed() && std::chrono::steady_clock::now() < give_up) {
        if (pumped()) {
          server_->pump(1);  // the buses it waits on are served by this thread
        } else {
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
      }
    };
    const std::vector<std::uint64_t> none(sent_on_bus_.size(), 0);
    const std::vector<std::uint64_t>& fw_sent = firmware_ ? firmware_->sent_on_bus() : none;
    for (std::size_t i = 0; proxy_ && i < proxy_->size(); ++i) {  // the proxy's fault counts are then whole
      wait_for([&] {
        return proxy_->taken(i, bus::FaultProxy::kPlantSide) >= sent_on_bus_[i] &&
               (!firmware_ || proxy_->taken(i, bus::FaultProxy::kFirmwareSide) >= fw_sent[i]);
      });
    }
    const std::size_t served = server_ ? server_->size() : 0;
    for (std::size_t i = 0; i < served; ++i) {
      if (proxy_) {
        wait_for([&] { return server_->stats(i).settled >= sent_on_bus_[i] + proxy_->forwarded(i, bus::FaultProxy::kPlantSide); });
      } else if (firmware_) {
        wait_for([&] { return server_->stats(i).settled >= sent_on_bus_[i] + fw_sent[i]; });
      } else {
        wait_for([&] {
          const bus::VirtualBusStats st = server_->stats(i);
          return st.queued == 0 && st.settled == st.frames;
        });
      }
    }
    const std::size_t behind_proxy = firmware_ && firmware_server_ && proxy_ ? firmware_server_->size() : 0;
    for (std::size_t i = 0; i < behind_proxy; ++i) {
      wait_for([&] { return firmware_server_->stats(i).settled >= fw_sent[i] + proxy_->forwarded(i, bus::FaultProxy::kFirmwareSide); });
    }
  }

  /// Reads what is left on the plant's ports after its last tick (the servos' nodes check it).
  void drain_plant_ports() {
    bus::Received rx;
    const std::uint32_t last_tick = ticks_ > 0 ? static_cast<std::uint32_t>(ticks_ - 1) : 0;
    for (bool any = true; any;) {  // until a sweep reads nothing (a group port may leave a message for the next)
      any = false;
      for (std::size_t b = 0; b < sim_ports_.size(); ++b) {
        while (sim_ports_[b]->receive(rx, 0)) {
          any = true;
          if (rx.withheld) {
            nodes_.on_withheld(rx.frame.id, b);
            continue;
          }
          nodes_.on_frame(rx.frame, last_tick, b);
          if (!rx.late) ++frames_received_;
        }
      }
    }
  }

  WalkSpec spec_;
  std::string path_;
  std::uint64_t period_ns_;
  plant::JointArray initial_targets_{};
  nodes::PlantNodes nodes_;
  std::unique_ptr<bus::LocalBus> local_;  // the in-process buses (BusSetup::can_url "local")
  std::unique_ptr<bus::VirtualBusServer> server_;  // the virtual buses (none on SocketCAN)
  std::unique_ptr<bus::VirtualBusServer> firmware_server_;  // the firmware's own virtual buses behind a proxy
  std::unique_ptr<bus::FaultProxy> proxy_;  // between the firmware's buses and the plant's (BusSetup::firmware_can_url)
  std::vector<std::unique_ptr<bus::Port>> sim_ports_;
  std::unique_ptr<BusLogger> logger_;
  std::vector<nodes::BusFrame> frames_;
  host::HostNode host_node_{};
  std::optional<host::HostCommand> host_command_;  ///< none: no host on the bus
  std::vector<can::Frame> host_frames_;
  bool host_heard_ = false;  ///< a host process's motion frame came
  std::size_t host_bus_ = nodes_.bus_of(can::kIdHostMotion);
  std::vector<can::Frame> burst_;  // one bus's share of frames_
  std::vector<std::pair<can::Frame, std::size_t>> late_;  // late commands (faults) and their bus, heard after the tick
  std::unique_ptr<fw::LinuxFirmware> firmware_;  // null when the firmware is another process
  std::mutex targets_mutex_;
  plant::JointArray fw_targets_{};           // guarded by targets_mutex_
  std::optional<fw::ControlState> fw_control_;  // guarded by targets_mutex_
  /// What the firmware's ticks leave for the trace: its targets and control state (made once,
  /// not at every tick).
  const fw::LinuxFirmware::TickHook on_firmware_tick_ = [this](std::uint32_t, const core::TickOutput<double>& out, const core::ControlLaw<double>& law) {
    const fw::ControlState control = fw::control_state(law);
    std::lock_guard<std::mutex> lock(targets_mutex_);
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) fw_targets_[i] = out.q_ref_rad[i];
    fw_control_ = control;
  };
  plant::JointArray targets_{};
  std::optional<fw::ControlState> control_;  // the last exchange's (the firmware in its thread)
  bool firmware_heard_ = false;               // its heartbeat came on every bus: it is there to answer
  std::optional<std::uint32_t> sent_ahead_;   // the tick whose frames firmware_view() sent
  plant::JointArray tau_{};
  std::uint64_t frames_sent_ = 0;
  std::uint64_t frames_received_ = 0;
  std::uint64_t ticks_ = 0;
  std::vector<std::uint64_t> sent_on_bus_;  // by the plant's nodes
  std::uint64_t t0_ns_ = 0;
  std::uint32_t deadline_misses_ = 0;
  std::uint32_t plant_overruns_ = 0;
  CommandLatency latency_;  // real time
  // Last: they end (in the destructor) before the nodes they run.
  NodeThread proxy_thread_;
  NodeThread firmware_thread_;
};

}  // namespace

std::unique_ptr<Link> make_link(const WalkSpec& spec) { return std::make_unique<BusLink>(spec); }

}  // namespace boogie::walk
