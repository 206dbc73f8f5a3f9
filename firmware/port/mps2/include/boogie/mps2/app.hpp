// The firmware application of the mps2 boards: the core's runner with the shipped policy
// (policies/default_policy.hpp, int16) and the float controller on the default harness, one
// step per tick of the board's 1 kHz timer, the watchdog fed each tick. src/main.cpp is the
// image; the host replay (tests/mcu) runs this same loop over the same stimulus, so that the
// two can be compared bit for bit.
#pragma once

#include <cstdint>

#include "boogie/core/firmware_runner.hpp"
#include "boogie/mps2/fnv1a.hpp"
#include "default_policy.hpp"

namespace boogie::mps2 {

using AppRunner = core::FirmwareRunner<float>;

/// The application's firmware, in static storage as a firmware holds it (the stack keeps frames only).
inline AppRunner g_app_runner{core::FirmwareNodeConfig{}, core::BusWiring{}, core::ControllerConfig{}, core::Gait::kTripod,
                              policy_data::kNet, policy_data::kMapping};

/// What the ticks cost, in the units of the board's clock (none on the host).
struct TickCost {
  std::uint32_t sum = 0;  ///< over every tick
  std::uint32_t max = 0;  ///< the worst tick
  void add(std::uint32_t v) {
    sum += v;
    max = v > max ? v : max;
  }
};

/// What the application did over a recording, for the board's console.
struct AppReport {
  std::uint32_t ticks = 0;
  std::uint32_t action_hash = 0;  ///< FNV-1a of the policy's actions, every tick
  /// The firmware's work in a tick: its frames through the node, the supervisor, the policy's
  /// slice, the controller, the six commands made. Not the driver's: the tick's frames are
  /// latched before, and the commands sent after, the clock runs.
  TickCost tick;
  TickCost policy;   ///< the policy's slice alone
  TickCost control;  ///< the tick without the policy's slice
  std::uint32_t worst_control_tick = 0;    ///< the tick of control.max
  std::uint32_t worst_control_frames = 0;  ///< the frames the node took in that tick
};

/// Runs `runner` (g_app_runner, fresh) while the bus brings frames (`can.latch()`: a recording ends; a robot's never
/// does). `board` gives wait_tick() (until the timer's next tick), feed_watchdog() and now()
/// (an up-counter).
template <class Can, class Board>
AppReport run_app(AppRunner& runner, Can& can, Board& board) {
  AppReport r;
  Fnv1a actions;
  while (can.latch()) {
    board.wait_tick();
    board.feed_watchdog();
    const std::uint32_t start = board.now();
    std::uint32_t policy_start = start, policy_end = start, end = start;
    const auto probe = [&](core::TickStage stage) {
      const std::uint32_t t = board.now();
      if (stage == core::TickStage::kPolicyBegin) policy_start = t;
      if (stage == core::TickStage::kPolicyEnd) policy_end = t;
      if (stage == core::TickStage::kCommandsMade) end = t;
    };
    const AppRunner::Step s = runner.step(can, probe);
    r.tick.add(end - start);
    r.policy.add(policy_end - policy_start);
    const std::uint32_t control = (end - start) - (policy_end - policy_start);
    if (control > r.control.max) {
      r.worst_control_tick = s.tick;
      r.worst_control_frames = s.intake.frames;
    }
    r.control.add(control);
    const auto& action = runner.law().policy()->action();
    actions.add(action.data(), sizeof action);
    ++r.ticks;
  }
  r.action_hash = actions.h;
  return r;
}

}  // namespace boogie::mps2
