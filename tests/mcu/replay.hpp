// The recorded SIL run replayed through the firmware, on the host and on the MCU alike: frames
// from a CAN driver (core::CanDriver; the stimulus buffer of a `boogie walk --bus can` run) into
// the node, a bus tick at a time (the frames up to the next tick's SYNC); once a tick's inputs
// are complete, the supervisor, the policy (int16) and the float controller run and the six
// commands go out through the driver. Hashed: the commands (by the driver) and the policy's
// actions; on the MCU, what each tick cost.
#pragma once

#include <array>
#include <cstdint>

#include "boogie/core/can_driver.hpp"
#include "tick_sequence.hpp"

namespace boogie::mcu_test {

/// What the ticks cost, in the units of the clock given to replay() (none on the host).
struct TickCost {
  std::uint32_t sum = 0;  ///< over every tick
  std::uint32_t max = 0;  ///< the worst tick
  void add(std::uint32_t v) {
    sum += v;
    max = v > max ? v : max;
  }
};

struct ReplayResult {
  std::uint32_t ticks = 0;
  std::uint32_t action_hash = 0;
  std::uint32_t dropped_frames = 0;  ///< beyond kMaxFramesPerTick in one bus tick (none expected)
  /// The firmware's work in a tick: its frames through the node, the supervisor, the policy's
  /// slice, the controller, the six commands made. Not the driver's: the tick's frames are read
  /// before, and the commands sent after, the clock runs.
  TickCost tick;
  TickCost policy;   ///< the policy's slice alone
  TickCost control;  ///< the tick without the policy's slice
  std::uint32_t worst_control_tick = 0;    ///< the tick (its SYNC's count) of control.max
  std::uint32_t worst_control_frames = 0;  ///< the frames the node took in that tick
};

/// Frames one bus tick may bring (28 in the default topology).
inline constexpr std::size_t kMaxFramesPerTick = 64;

/// Replays every frame `can` has through `fw` (fresh). `now()` reads a clock (an up-counter).
template <class Clock>
ReplayResult replay(Firmware& fw, core::CanDriver& can, Clock&& now) {
  Hash actions;
  ReplayResult r;
  static std::array<can::Frame, kMaxFramesPerTick> frames;  // static: a firmware's buffers are not on the stack
  static std::array<std::size_t, kMaxFramesPerTick> buses;
  can::Frame f;
  std::size_t bus = 0;
  bool have = can.receive(f, bus);
  while (have) {
    // A bus tick's frames: the SYNCs and what follows them, up to the next tick's SYNC.
    std::size_t n = 0;
    bool past_sync = false;
    for (; have; have = can.receive(f, bus)) {
      const bool sync = f.id == can::kIdSync;
      if (sync && past_sync) break;
      past_sync = past_sync || !sync;
      if (n == frames.size()) {
        ++r.dropped_frames;
        continue;
      }
      frames[n] = f;
      buses[n++] = bus;
    }
    const std::uint32_t start = now();
    for (std::size_t k = 0; k < n; ++k) fw.node.on_frame(frames[k], buses[k], fw.node.last_sync_tick());
    if (!fw.node.inputs_complete()) continue;
    const std::uint32_t tick = fw.node.last_sync_tick();
    fw.node.supervise(tick);
    const std::uint32_t policy_start = now();
    const core::CpgInput<float>& input = fw.policy.tick(tick, fw.node.sensors(), fw.node.body());
    const std::uint32_t policy_end = now();
    const auto& commands = fw.node.commands(fw.controller.tick(fw.node.sensors(), input).tau_Nm);
    const std::uint32_t end = now();
    // The default topology: legs 1-2 on can0, 3-4 on can1, 5-6 on can2.
    for (const can::Frame& c : commands) can.send(static_cast<std::size_t>(c.id - can::kIdLegCommand) / 2, c);
    r.tick.add(end - start);
    r.policy.add(policy_end - policy_start);
    const std::uint32_t control = (end - start) - (policy_end - policy_start);
    if (control > r.control.max) {
      r.worst_control_tick = tick;
      r.worst_control_frames = static_cast<std::uint32_t>(n);
    }
    r.control.add(control);
    actions.add(fw.policy.action().data(), sizeof fw.policy.action());
    ++r.ticks;
  }
  r.action_hash = actions.h;
  return r;
}

}  // namespace boogie::mcu_test
