// The MCU side of the recorded-run replay: the stimulus QEMU loaded at BOOGIE_STIMULUS_ADDR (the
// board's PSRAM) through the firmware; prints what host_replay prints, then the firmware's
// instructions per tick, on average and in the worst tick: the whole tick (the node with the
// tick's frames, the policy's slice, the float controller, the commands), the tick without the
// policy's slice, the slice alone; the worst control tick's number and frames; and the stack's
// high-water mark.
#include "boogie/mps2/semihosting.hpp"
#include "boogie/mps2/stack.hpp"
#include "boogie/mps2/stimulus_can.hpp"
#include "boogie/mps2/timer.hpp"
#include "replay.hpp"

namespace {

namespace mps2 = boogie::mps2;

boogie::mcu_test::Firmware g_firmware;

}  // namespace

int main() {
  mps2::StimulusCan can(reinterpret_cast<const std::uint8_t*>(BOOGIE_STIMULUS_ADDR), 16U << 20);
  if (!can.valid()) {
    mps2::write("no stimulus at the PSRAM (QEMU: -device loader,file=STIMULUS,addr=...)\n");
    return 1;
  }
  mps2::start_timer();
  const auto r = boogie::mcu_test::replay(g_firmware, can, [] { return mps2::timer_counts(); });
  mps2::print("frames ", can.count());
  mps2::print(" ticks ", r.ticks);
  mps2::print(" commands ", can.sent());
  mps2::print(" ", can.sent_hash(), true);
  mps2::print(" actions ", r.action_hash, true);
  mps2::print(" dropped ", r.dropped_frames);
  mps2::write("\n");
  // Instructions (40 a timer count; the timer reads around the policy's slice included).
  const auto per_tick = [&](const char* name, const boogie::mcu_test::TickCost& c) {
    mps2::print(name, r.ticks == 0 ? 0 : c.sum * mps2::kInstructionsPerTimerCount / r.ticks);
    mps2::print(" max ", c.max * mps2::kInstructionsPerTimerCount);
  };
  per_tick("instructions-per-tick ", r.tick);
  per_tick(" control ", r.control);
  per_tick(" policy ", r.policy);
  mps2::print(" worst-control-tick ", r.worst_control_tick);
  mps2::print(" frames ", r.worst_control_frames);
  mps2::print(" stack-bytes ", mps2::stack_used_bytes());
  mps2::write("\n");
  return 0;
}
