// How the firmware and the plant of a walk talk: frames over CAN buses, always — the local bus
// (the firmware's node run by the walk's thread), the virtual bus or SocketCAN (the firmware in
// its own thread, or another process), a proxy between two segments.
#pragma once

#include <memory>
#include <optional>

#include "boogie/host/command.hpp"
#include "boogie/plant/sensors.hpp"
#include "boogie/walk/walk.hpp"

namespace boogie::walk {

class Link {
 public:
  virtual ~Link() = default;
  /// Tick `tick`: what the sensors read goes to the firmware, and the torques its servos then
  /// apply come back.
  virtual const plant::JointArray& exchange(std::uint32_t tick, const plant::SensorReadings& r) = 0;
  /// The firmware's joint targets of the last tick (for the trace).
  virtual const plant::JointArray& targets() const = 0;
  /// The first tick's targets, before any exchange (the initial pose).
  virtual plant::JointArray initial_targets() const = 0;
  /// The CPG input from the next exchange on.
  virtual void set_input(const core::CpgInput<double>& input) = 0;
  /// What the host commands at the tick sent next (the walk's host node sends it with the
  /// plant's frames).
  virtual void set_host_command(const host::HostCommand& command) = 0;
  /// A host's motion frame has been heard on the plant's buses (a host in another process).
  virtual bool host_heard() const { return false; }
  /// Bus figures for the summary.
  virtual void report(WalkSummary&) {}
  /// The controller's state after the last exchange, where the firmware runs in this process.
  virtual std::optional<fw::ControlState> control() const { return std::nullopt; }
  /// Tick `tick`'s frames carrying `r` sent and decoded by the firmware's node (exchange() then
  /// does not send them again); what it knows then. The local bus only.
  virtual FirmwareView firmware_view(std::uint32_t tick, const plant::SensorReadings& r) = 0;
};

std::unique_ptr<Link> make_link(const WalkSpec& spec);

}  // namespace boogie::walk
