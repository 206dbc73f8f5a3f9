// The firmware image of the mps2 boards (AN386 Cortex-M4F, AN500 Cortex-M7): what a robot built
// on one flashes. Start-up (startup.cpp), then the runner with the shipped policy (app.hpp) on
// the SysTick's 1 kHz tick, the watchdog fed once a tick: a loop that hangs misses its feeds,
// the watchdog's NMI says so, and its reset follows.
//
// The boards have no CAN controller: the stimulus QEMU loaded at BOOGIE_STIMULUS_ADDR (the
// board's PSRAM) is the bus. When it ends, the image prints on the semihosting console what a
// replay compares (tests/mcu/run_replay.sh): its frames, ticks, commands and actions (hashes),
// then the firmware's instructions per tick (QEMU -icount shift=0: one instruction a ns) — the
// whole tick, the tick without the policy's slice, the slice alone — the worst control tick's
// number and frames, the timer ticks it missed and the stack's high-water mark.
//
// BOOGIE_HANG_AT_TICK (a test build): the loop hangs at that tick, for the watchdog to end.
#include <cstdint>

#include "boogie/mps2/app.hpp"
#include "boogie/mps2/semihosting.hpp"
#include "boogie/mps2/stack.hpp"
#include "boogie/mps2/stimulus_can.hpp"
#include "boogie/mps2/systick.hpp"
#include "boogie/mps2/timer.hpp"
#include "boogie/mps2/watchdog.hpp"

namespace {

namespace mps2 = boogie::mps2;

constexpr std::uint32_t kTickRate_Hz = 1000;
constexpr std::uint32_t kWatchdogTimeout_ms = 10;  // ten ticks without a feed: the NMI; ten more: the reset

volatile std::uint32_t g_timer_ticks = 0;  // SysTick interrupts so far

/// The board as the application loop needs it.
class Board {
 public:
  /// Until the timer's next tick; a tick the loop overran (it came while the step ran) is missed.
  void wait_tick() {
    mps2::sleep_until_changed(&g_timer_ticks, seen_);
    const std::uint32_t now = g_timer_ticks;
    missed_ += now - seen_ - 1U;
    seen_ = now;
#ifdef BOOGIE_HANG_AT_TICK
    if (++steps_ == BOOGIE_HANG_AT_TICK) {
      mps2::write("boogie-app: hanging (test build)\n");
      for (;;) asm volatile("" ::: "memory");
    }
#endif
  }
  void feed_watchdog() { mps2::feed_watchdog(); }
  std::uint32_t now() const { return mps2::timer_counts(); }
  std::uint32_t missed() const { return missed_; }

 private:
  std::uint32_t seen_ = 0;
  std::uint32_t missed_ = 0;
#ifdef BOOGIE_HANG_AT_TICK
  std::uint32_t steps_ = 0;
#endif
};

Board g_board;
// The board's CAN driver, in static storage (its receive queue holds a bus tick's frames).
mps2::StimulusCan g_can(reinterpret_cast<const std::uint8_t*>(BOOGIE_STIMULUS_ADDR), 16U << 20);

}  // namespace

extern "C" void SysTick_Handler() { g_timer_ticks = g_timer_ticks + 1U; }

extern "C" [[noreturn]] void NMI_Handler() {
  mps2::write("boogie-app: watchdog: the loop missed its feeds; reset\n");
  for (;;) asm volatile("" ::: "memory");  // the watchdog's second timeout resets the board
}

int main() {
  mps2::write("boogie-app: start\n");
  mps2::StimulusCan& can = g_can;
  if (!can.valid()) {
    mps2::write("no stimulus at the PSRAM (QEMU: -device loader,file=STIMULUS,addr=...)\n");
    return 1;
  }
  mps2::start_timer();
  mps2::start_watchdog(kWatchdogTimeout_ms);
  mps2::start_systick(kTickRate_Hz);
  const mps2::AppReport r = mps2::run_app(mps2::g_app_runner, can, g_board);
  mps2::print("frames ", can.count());
  mps2::print(" ticks ", r.ticks);
  mps2::print(" commands ", can.sent());
  mps2::print(" ", can.sent_hash(), true);
  mps2::print(" actions ", r.action_hash, true);
  mps2::print(" dropped ", can.dropped());
  mps2::write("\n");
  // Instructions (40 a timer count; the timer reads around the policy's slice included).
  const auto per_tick = [&](const char* name, const mps2::TickCost& c) {
    mps2::print(name, r.ticks == 0 ? 0 : c.sum * mps2::kInstructionsPerTimerCount / r.ticks);
    mps2::print(" max ", c.max * mps2::kInstructionsPerTimerCount);
  };
  per_tick("instructions-per-tick ", r.tick);
  per_tick(" control ", r.control);
  per_tick(" policy ", r.policy);
  mps2::print(" worst-control-tick ", r.worst_control_tick);
  mps2::print(" frames ", r.worst_control_frames);
  mps2::print(" missed-timer-ticks ", g_board.missed());
  mps2::print(" stack-bytes ", mps2::stack_used_bytes());
  mps2::write("\n");
  return 0;
}
