// The firmware's Linux port: the portable core's FirmwareNode and controller as a node on the
// robot's CAN buses, reached through bus ports (SocketCAN or the virtual bus) and nothing else.
// The same core runs in the MCU image; this port only moves frames and keeps time.
//
// Under fault injection (lock-step, bus/faults.hpp) a tick runs once each of its frames has
// come or been withheld, and a tick whose every SYNC was lost keeps the node's own count.
//
// Start-up handshake: until the first SYNC the node announces itself with its heartbeat on every
// bus every 100 ms; the time master (`boogie sim`, or the walk's plant) starts ticking once it
// has heard that heartbeat on every bus. Then, each time every joint has reported: the
// supervisor's step, the control tick, the six leg commands (each bus's in one batch), and the
// heartbeat every 100 ticks.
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

#include "boogie/bus/port.hpp"
#include "boogie/bus/topology.hpp"
#include "boogie/core/firmware_node.hpp"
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

class LinuxFirmware {
 public:
  /// Called after every control tick `tick` with the controller's output (targets and torques)
  /// and the driver, whose state() the telemetry reads.
  using TickHook = std::function<void(std::uint32_t tick, const core::TickOutput<double>&, const Driver&)>;

  /// `ports[b]` is the node's port on bus b of `topology`.
  LinuxFirmware(const ControlSpec& control, const core::FirmwareNodeConfig& node, const bus::Topology& topology,
                std::vector<std::unique_ptr<bus::Port>> ports);

  /// Serves the buses until `stop` is set, the bus closes, or (if `idle_s` > 0) no SYNC has come
  /// for `idle_s` after the first. Throws std::runtime_error if a bus fails.
  RunEnd run(const std::atomic<bool>& stop, double idle_s = 0.0, const TickHook& on_tick = {});

  /// One pass of run()'s loop, for a caller that drives the node from its own thread (the walk
  /// over the in-process bus): reads every frame waiting on each port without waiting, then runs
  /// the tick if its inputs are all accounted for (and sends its commands).
  struct Poll {
    bool heard_sync = false;  ///< a SYNC was among the frames
    bool ticked = false;      ///< a control tick ran
  };
  Poll poll(const TickHook& on_tick = {});
  /// The heartbeat on every bus: "here I am", before the time master's first SYNC.
  void announce();

  /// The CPG input from the next tick on; callable from another thread while run() runs.
  void set_input(const core::CpgInput<double>& input);

  /// The controller's output before the first tick: the initial pose's targets.
  const core::TickOutput<double>& initial_output() const { return driver_.output(); }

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
  void send_on_every_bus(const can::Frame& f);
  /// Reads every frame waiting on each port into the node; late ones into late_.
  void read_buses(Poll& result);

  Driver driver_;
  core::FirmwareNode<double> node_;
  std::vector<std::size_t> bus_of_id_;
  std::vector<std::unique_ptr<bus::Port>> ports_;
  std::vector<std::vector<can::Frame>> bursts_;  // a tick's frames, by bus
  std::vector<std::pair<can::Frame, std::size_t>> late_;  // late frames (faults) and their bus, read after the tick
  FirmwareReport report_;
  std::mutex input_mutex_;
  std::optional<core::CpgInput<double>> next_input_;  // guarded by input_mutex_
  TestSeam seam_;
};

}  // namespace boogie::fw
