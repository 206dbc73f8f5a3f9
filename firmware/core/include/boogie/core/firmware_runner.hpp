// The firmware's tick, written once: every port runs it (the Linux port, and through it every
// walk of the simulator; the MCU firmware image and its host replay; the MCU tests).
//
//   receive(): every frame the driver holds, through the node (E2E checks, decoding);
//   tick():    the supervisor's step, the control law (the host's frames through the mode
//              machine, the policy's slice, CPG and PD), the six leg commands on their buses, and
//              every kHeartbeatPeriodTicks-th tick the heartbeat (with the robot's mode) on every bus;
//   step():    both, as a firmware on a timer runs them: at each tick, what came since the last.
//
// When a tick is due is the caller's: the MCU application's 1 kHz timer, or in the simulator's
// lock-step the bus's gate (bus/lock_step_gate.hpp) that knows when a tick's frames are all in.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "boogie/common/can/protocol.hpp"
#include "boogie/core/can_driver.hpp"
#include "boogie/core/control_law.hpp"
#include "boogie/core/firmware_node.hpp"

namespace boogie::core {

/// How the firmware is wired: how many buses it sits on (at most kMaxBuses), and the bus each
/// leg's command goes on.
struct BusWiring {
  std::size_t buses = can::kDefaultBuses;
  std::array<std::uint8_t, robot::kNumLegs> leg_bus = [] {
    std::array<std::uint8_t, robot::kNumLegs> b{};
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) b[leg] = static_cast<std::uint8_t>(can::default_bus_of_leg(leg));
    return b;
  }();
};

/// What receive() took in.
struct Intake {
  std::uint32_t frames = 0;
  bool sync = false;  ///< a SYNC was among them
};

/// Frames one receive() takes at most (the rest wait in the driver for the next): a bounded loop,
/// above the 40 a heartbeat tick brings and a babbling bus's share of a tick.
inline constexpr std::uint32_t kMaxFramesPerReceive = 256;

template <Scalar T>
class FirmwareRunner {
 public:
  /// The control law is made in place from `law_args` (ControlLaw's constructors): a firmware's
  /// runner lives in static storage, and a law made on the stack and copied would cost its size there.
  template <class... LawArgs>
  explicit FirmwareRunner(const FirmwareNodeConfig& node, const BusWiring& wiring, const LawArgs&... law_args)
      : law_(law_args...), node_(node), wiring_(wiring) {}

  /// Every frame `can` holds (up to kMaxFramesPerReceive), through the node, each as a frame of
  /// the tick it belongs to (FirmwareNode::next_tick()).
  template <CanDriver Can>
  Intake receive(Can& can) {
    Intake r;
    std::size_t bus = 0;
    for (; r.frames < kMaxFramesPerReceive; ++r.frames) {
      const can::Frame* f = can.receive(bus);
      if (f == nullptr) break;
      r.sync = r.sync || f->id == can::kIdSync;
      node_.on_frame(*f, bus, node_.next_tick());
    }
    return r;
  }

  /// The tick; returns its number. `probe` is called at the stages of TickStage.
  template <CanDriver Can, class Probe = NoProbe>
  std::uint32_t tick(Can& can, Probe&& probe = {}) {
    const std::uint32_t tick = node_.begin_tick();
    node_.supervise(tick);
    const auto& out = law_.tick(tick, node_.sensors(), node_.body(), node_.host(), probe);
    const auto& commands = node_.commands(out.tau_Nm, law_.servos_on());
    probe(TickStage::kCommandsMade);
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) can.send(wiring_.leg_bus[leg], commands[leg]);
    if (tick % FirmwareNode<T>::kHeartbeatPeriodTicks == 0) announce(can);
    return tick;
  }

  /// receive() then tick().
  struct Step {
    Intake intake;
    std::uint32_t tick;
  };
  template <CanDriver Can, class Probe = NoProbe>
  Step step(Can& can, Probe&& probe = {}) {
    const Intake intake = receive(can);
    return {intake, tick(can, probe)};
  }

  /// The heartbeat, carrying the node's state, on every bus: tick() sends it on its period, and
  /// a port before the first SYNC to announce the node (the time master starts once it has heard it).
  template <CanDriver Can>
  void announce(Can& can) {
    const can::Frame h = node_.heartbeat(static_cast<std::uint8_t>(law_.modes().mode()));
    for (std::size_t b = 0; b < wiring_.buses && b < kMaxBuses; ++b) can.send(b, h);
  }

  /// The last tick's targets and torques (before the first: the initial pose's).
  const TickOutput<T>& output() const { return law_.output(); }
  ControlLaw<T>& law() { return law_; }
  const ControlLaw<T>& law() const { return law_; }
  FirmwareNode<T>& node() { return node_; }
  const FirmwareNode<T>& node() const { return node_; }
  const BusWiring& wiring() const { return wiring_; }

 private:
  ControlLaw<T> law_;
  FirmwareNode<T> node_;
  BusWiring wiring_;
};

}  // namespace boogie::core
