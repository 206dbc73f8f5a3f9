// The recorded SIL run replayed through the firmware, on the host and on the MCU alike: frames
// from a CAN driver (core::CanDriver; the stimulus buffer of a `boogie walk --bus can` run) into
// the node; each time a tick's frames are complete, the supervisor, the policy (int16) and the
// float controller run and the six commands go out through the driver. Hashed: the commands
// (by the driver) and the policy's actions.
#pragma once

#include <cstdint>

#include "boogie/core/can_driver.hpp"
#include "tick_sequence.hpp"

namespace boogie::mcu_test {

struct ReplayResult {
  std::uint32_t ticks = 0;
  std::uint32_t action_hash = 0;
};

/// Replays every frame `can` has through `fw` (fresh); `mark(true/false)` around it (the timer).
template <class Mark>
ReplayResult replay(Firmware& fw, core::CanDriver& can, Mark&& mark) {
  Hash actions;
  ReplayResult r;
  can::Frame f;
  std::size_t bus = 0;
  mark(true);
  while (can.receive(f, bus)) {
    fw.node.on_frame(f, bus, fw.node.last_sync_tick());
    if (!fw.node.inputs_complete()) continue;
    const std::uint32_t tick = fw.node.last_sync_tick();
    fw.node.supervise(tick);
    const auto& out = fw.controller.tick(fw.node.sensors(), fw.policy.tick(tick, fw.node.sensors(), fw.node.body()));
    // The default topology: legs 1-2 on can0, 3-4 on can1, 5-6 on can2.
    for (const can::Frame& c : fw.node.commands(out.tau_Nm)) can.send(static_cast<std::size_t>(c.id - can::kIdLegCommand) / 2, c);
    actions.add(fw.policy.action().data(), sizeof fw.policy.action());
    ++r.ticks;
  }
  mark(false);
  r.action_hash = actions.h;
  return r;
}

}  // namespace boogie::mcu_test
