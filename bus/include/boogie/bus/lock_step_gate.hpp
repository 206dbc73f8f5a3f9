// When a lock-stepped firmware's tick is due: once every frame the tick brings to the firmware
// has come or will not come. A real firmware ticks on its timer and reads what has come; the
// simulator's lock-step has no wall clock, so it ticks when the tick's frames are all off the
// wire — then what the policy observes never depends on the order the buses' threads delivered
// them in, and a run under faults is reproducible.
//
// A tick brings, on each bus after that bus's SYNC: the joints' feedback and the feet's, on the
// IMU's ticks (every 4th) its three frames, and on heartbeat ticks the heartbeats of the servo
// nodes, the IMU and the time master (one on each bus). Each either arrives (usable or not) or
// is withheld: a fault-injecting bus's notice (Received::withheld) that it will not come. What a
// bus brings before its next SYNC (a repeated copy, a late frame) is the old tick's.
//
// The gate reads frames and notices only; the firmware's node never hears a notice.
#pragma once

#include <cstddef>
#include <cstdint>

#include "boogie/common/can/frame.hpp"

namespace boogie::bus {

class LockStepGate {
 public:
  /// For a firmware on `buses` buses (1..8).
  explicit LockStepGate(std::size_t buses);

  /// A frame that reached the firmware on bus `bus` (not a late one: that is read after its tick).
  void on_frame(const can::Frame& f, std::size_t bus);
  /// The frame of `id` due now on bus `bus` will not come.
  void on_withheld(std::uint16_t id, std::size_t bus);

  /// Every frame tick `tick` brings (the one the firmware runs next: FirmwareNode::next_tick())
  /// has come or been withheld.
  bool accounted(std::uint32_t tick) const;
  /// Tick `tick` has run: what comes from now on is the next one's.
  void close(std::uint32_t tick);

 private:
  void account(std::uint16_t id, std::size_t bus);

  std::size_t buses_;
  std::uint32_t open_buses_ = 0;  // buses whose SYNC (or its notice) has come since the last tick
  std::uint32_t seen_joints_ = 0;
  std::uint32_t seen_feet_ = 0;
  std::uint32_t seen_imu_ = 0;         // attitude, rate, acceleration
  std::uint32_t seen_heartbeats_ = 0;  // servo nodes (bits 0-5), IMU (6), the time master's on each bus (8+)
  bool ticked_ = false;
  std::uint32_t last_tick_ = 0;
};

}  // namespace boogie::bus
