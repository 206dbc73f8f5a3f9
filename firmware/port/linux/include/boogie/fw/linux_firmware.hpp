// The firmware's Linux port: the portable core's runner (core::FirmwareRunner: the node, the
// control law, the tick) as a node on the robot's CAN buses, reached through bus ports
// (SocketCAN, the virtual or the local bus) and nothing else. The same runner runs in the MCU
// application; this port only moves frames and keeps time. In lock-step a tick runs once the
// gate (bus/lock_step_gate.hpp) has every frame it brings, come or withheld under fault
// injection; a tick whose every SYNC was lost keeps the node's own count.
//
// Start-up handshake: until the first SYNC the node announces itself with its heartbeat on every
// bus every 100 ms; the time master (`boogie sim`, or the walk's plant) starts ticking once it
// has heard that heartbeat on every bus. Then the runner's ticks, each bus's frames of a tick in
// one batch.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "boogie/bus/lock_step_gate.hpp"
#include "boogie/bus/port.hpp"
#include "boogie/bus/topology.hpp"
#include "boogie/core/firmware_node.hpp"
#include "boogie/core/firmware_runner.hpp"
#include "boogie/fw/control.hpp"

namespace boogie::fw {

/// What the firmware did, for summaries.
struct FirmwareReport {
  std::uint64_t frames_sent = 0;
  std::vector<std::uint64_t> sent_on_bus;  ///< by bus index
  std::uint64_t heartbeats_sent = 0;       ///< frames, counting each bus's copy
  core::FirmwareNodeCounters node{};       ///< frames heard, unexpected, rejected, SAFE entries, E2E
  core::FirmwareState state = core::FirmwareState::kOperational;
  /// The largest |torque| the controller computed, before the wire's quantisation and clamp [N·m]:
  /// where a broken limit shows first (the encoder and the plant both clamp after it).
  double max_abs_controller_torque_Nm = 0.0;
  /// The supervisor's state from each tick it changed on (the node starts OPERATIONAL).
  struct StateChange {
    std::uint32_t tick;
    core::FirmwareState state;
  };
  std::vector<StateChange> state_changes;
};

/// Test-only: what the firmware sends, rewritten, to show that the torque checks fail when the
/// limit is broken. `torques` rewrites the controller's torques of tick `tick` before the port
/// records and quantises them; `frames` rewrites the six encoded command frames before they go
/// (a frame it changes needs its CRC made again: tests/support/torque_limit.hpp does). Empty in
/// every product path.
struct TestSeam {
  std::function<void(std::uint32_t tick, std::array<double, robot::kNumJoints>& tau_Nm)> torques;
  std::function<void(std::uint32_t tick, std::array<can::Frame, robot::kNumLegs>& commands)> frames;
};

enum class RunEnd : std::uint8_t {
  kStopped,    ///< the stop flag was set
  kBusClosed,  ///< the virtual bus's server ended (the simulator finished)
  kIdle,       ///< SYNCs had come, then none for the idle time (the time master stopped)
};

/// The core's CanDriver over bus ports: what read_buses() took off the ports waits here for the
/// runner, and what the runner sends goes out on each bus in one batch at flush().
class PortsCan {
 public:
  explicit PortsCan(std::size_t buses) : bursts_(buses) {}
  const can::Frame* receive(std::size_t& bus);
  void send(std::size_t bus, const can::Frame& f) { bursts_.at(bus).push_back(f); }

  /// A frame for the runner's next receive().
  void hold(const can::Frame& f, std::size_t bus) { held_.emplace_back(f, bus); }
  bool empty() const { return next_ == held_.size(); }
  /// The frames each bus's burst holds (what the runner sent since the last flush()).
  std::vector<std::vector<can::Frame>>& bursts() { return bursts_; }

 private:
  std::vector<std::pair<can::Frame, std::size_t>> held_;
  std::size_t next_ = 0;
  std::vector<std::vector<can::Frame>> bursts_;
};

class LinuxFirmware {
 public:
  using Runner = core::FirmwareRunner<double>;
  /// Called after every control tick `tick`, before its commands go, with the controller's output
  /// (targets and torques) and the control law, whose state the telemetry reads.
  using TickHook = std::function<void(std::uint32_t tick, const core::TickOutput<double>&, const core::ControlLaw<double>&)>;

  /// `ports[b]` is the node's port on bus b of `topology`.
  LinuxFirmware(const ControlSpec& control, const core::FirmwareNodeConfig& node, const bus::Topology& topology,
                std::vector<std::unique_ptr<bus::Port>> ports);

  /// Serves the buses until `stop` is set, the bus closes, or (if `idle_s` > 0) no SYNC has come
  /// for `idle_s` after the first. Throws std::runtime_error if a bus fails.
  RunEnd run(const std::atomic<bool>& stop, double idle_s = 0.0, const TickHook& on_tick = {});

  /// One pass of run()'s loop, for a caller that drives the node from its own thread (the walk
  /// over the in-process bus): reads every frame waiting on each port without waiting, then runs
  /// the tick if the lock-step gate says its frames are all in (and sends its commands).
  struct Poll {
    bool heard_sync = false;  ///< a SYNC was among the frames
    bool ticked = false;      ///< a control tick ran
  };
  Poll poll(const TickHook& on_tick = {});
  /// Reads every frame waiting on each port into the node, without a tick.
  Poll receive();
  /// The heartbeat on every bus: "here I am", before the time master's first SYNC.
  void announce();

  /// The CPG input from the next tick on; callable from another thread while run() runs.
  void set_input(const core::CpgInput<double>& input);

  /// The controller's output: before the first tick the initial pose's targets, then the last
  /// tick's. With the law, for a caller in the firmware's thread (not while run() runs).
  const core::TickOutput<double>& output() const { return runner_.output(); }
  const core::ControlLaw<double>& law() const { return runner_.law(); }
  /// The node: what it decoded so far (the sensors the next tick's law reads). Not while run() runs.
  const core::FirmwareNode<double>& node() const { return runner_.node(); }

  /// At the end of a run (after run() has returned, once the buses have handed on all they
  /// carried): reads and checks every frame still waiting, without a tick, so that the counters
  /// hold every frame that reached the node (a duplicate or a corrupted copy in the last tick's
  /// tail would otherwise go uncounted).
  void drain();

  /// What it did so far (call after run() has returned).
  FirmwareReport report();
  /// Frames sent on each bus so far (call after run() has returned).
  const std::vector<std::uint64_t>& sent_on_bus() const { return report_.sent_on_bus; }

  /// Test-only (TestSeam); before the first tick.
  void set_test_seam(TestSeam seam) { seam_ = std::move(seam); }

 private:
  /// Each bus's frames the runner sent, in one batch per bus.
  void flush();
  /// Takes every frame waiting on each port: to the gate and the node, late ones after the tick;
  /// returns how many it took (frames and notices).
  std::size_t read_buses(Poll& result);
  /// The runner's receive() until the driver is empty.
  void take_held();

  std::shared_ptr<const QuantisedPolicy> policy_;  // the weights the runner's policy views
  Runner runner_;
  bus::LockStepGate gate_;
  std::vector<std::unique_ptr<bus::Port>> ports_;
  PortsCan can_;
  std::vector<std::pair<can::Frame, std::size_t>> late_;  // late frames (faults) and their bus, read after the tick
  FirmwareReport report_;
  std::mutex input_mutex_;
  std::optional<core::CpgInput<double>> next_input_;  // guarded by input_mutex_
  TestSeam seam_;
};

}  // namespace boogie::fw
