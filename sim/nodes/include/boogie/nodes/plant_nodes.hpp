// The robot's bus nodes around the ODE plant: the six leg servo boards, the six foot sensors,
// the IMU, and the time master (SYNC). They turn sensor readings into frames and command frames
// into the torques the servos apply.
//
// A servo applies the latest valid command of its leg; zero torque when that command disables
// it, when no valid command has arrived for `command_timeout_ticks`, or after an e-stop.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "boogie/bus/faults.hpp"
#include "boogie/bus/topology.hpp"
#include "boogie/common/can/e2e.hpp"
#include "boogie/common/can/protocol.hpp"
#include "boogie/plant/sensors.hpp"

namespace boogie::nodes {

struct PlantNodesConfig {
  std::uint32_t command_timeout_ticks = 3;
  /// Servo nodes that stop and restart (fault injection, bus/faults.hpp): while off, a leg's
  /// servos apply no torque and hear nothing (the bus silences their frames); back on, the node
  /// starts afresh as at power-up — its E2E counters at 0, no command until a valid one comes.
  std::vector<bus::FaultWindow> servo_stop;
};

struct PlantNodesCounters {
  std::uint32_t frames = 0;
  std::uint32_t unexpected = 0;  ///< ids the plant's nodes do not read: ignored
  std::uint32_t rejected = 0;    ///< failed the E2E check: ignored
  std::uint32_t timeout_ticks = 0;  ///< leg-ticks at zero torque for want of a valid command
  std::uint32_t off_ticks = 0;      ///< leg-ticks a servo node was off (fault injection)
  std::uint32_t restarts = 0;       ///< servo nodes restarted
  /// The largest |torque| any accepted command frame carried [kTorqueLsb_Nm counts], before the
  /// servo's (the plant's) clamp: a command beyond the limit shows here.
  std::int32_t max_abs_command_counts = 0;
  can::E2eCounters command_e2e{};
  can::E2eCounters e2e{};           ///< every stream the nodes check: commands, e-stop, the firmware's and host's heartbeats
};

/// A frame and the topology bus (index) it goes out on.
using BusFrame = std::pair<std::size_t, can::Frame>;

class PlantNodes {
 public:
  PlantNodes(const bus::Topology& topology, const PlantNodesConfig& config = {});

  /// Tick `tick`'s frames: SYNC on every bus, then every servo's and foot's reading and, every
  /// 4th tick, the IMU's; heartbeats every 100th.
  void emit(std::uint32_t tick, const plant::SensorReadings& r, std::vector<BusFrame>& out);

  /// A frame heard on bus `bus`.
  void on_frame(const can::Frame& f, std::uint32_t tick, std::size_t bus = 0);
  /// Lock-step with fault injection: the frame of `id` due this tick on bus `bus` will not come.
  void on_withheld(std::uint16_t id, std::size_t bus);

  /// Every leg's command answering tick `tick` has arrived (in real time a command that answers
  /// an earlier tick is applied, but it is late).
  bool commands_complete(std::uint32_t tick) const;
  /// Every leg's command of tick `tick` has arrived, arrived unusable (corrupted, out of
  /// sequence) or been withheld, or its servo node is off — and on heartbeat ticks the
  /// firmware's heartbeat on every bus, so that the tick's frames are all off the wire before the
  /// next SYNC: lock-step waits for this. Without faults it holds once commands_complete() does
  /// and the heartbeats have come.
  bool commands_accounted(std::uint32_t tick) const;

  /// The torques the servos apply for this tick [N·m, quantised as on the wire].
  plant::JointArray torques(std::uint32_t tick);

  bool estopped() const { return estopped_; }
  const PlantNodesCounters& counters();
  /// The bus that carries id `id` (for device frames: their one bus).
  std::size_t bus_of(std::uint16_t id) const;

 private:
  struct Leg {
    can::LegCommand command{};
    bool valid = false;
    bool fresh = false;  ///< a command arrived since the last torques()
    std::uint8_t answered_mod8 = 0xFF;  ///< the tick (mod 8) the latest command answers
    std::uint32_t tick = 0;  ///< when the last valid command arrived
    bool accounted = false;  ///< this tick's command came unusable or was withheld
    bool off = false;        ///< the servo node is off (fault injection)
    can::E2eReceiver rx{};
  };
  /// Switches leg servo nodes off and on by the fault plan at tick `tick`.
  void power(std::uint32_t tick);

  /// No valid command within the timeout (or none yet).
  bool timed_out_at(const Leg& l, std::uint32_t tick) const { return !l.valid || tick - l.tick > config_.command_timeout_ticks; }
  /// The leg's servos apply its latest command.
  bool applies(const Leg& l, std::uint32_t tick) const { return !l.off && !timed_out_at(l, tick) && l.command.enable && !estopped_; }
  can::E2eSender& tx(std::uint16_t id) { return tx_[can::message_index(id)]; }

  std::size_t buses_;
  double rate_hz_;
  std::vector<std::size_t> bus_of_id_;  // indexed by id
  PlantNodesConfig config_;
  std::array<Leg, robot::kNumLegs> legs_{};
  std::array<can::E2eSender, can::kMessageCount> tx_{};
  can::E2eReceiver estop_rx_{};
  std::array<can::E2eReceiver, 8> firmware_heartbeat_rx_{};  // by bus: it sends one counter on every bus
  can::E2eReceiver host_heartbeat_rx_{};
  std::uint32_t firmware_heartbeats_seen_ = 0;  // by bus, this tick (lock-step)
  bool estopped_ = false;
  can::E2eCounters restarted_e2e_{};  // the command receivers' counts before their node restarted
  PlantNodesCounters counters_{};
};

}  // namespace boogie::nodes
