// The MCU side of the recorded-run replay: the stimulus QEMU loaded at BOOGIE_STIMULUS_ADDR (the
// board's PSRAM) through the firmware; prints what host_replay prints, then the instructions per
// tick (the node with all the tick's frames, the policy's slice, the float controller) and the
// stack's high-water mark.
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
  std::uint32_t counts = 0;
  const auto r = boogie::mcu_test::replay(g_firmware, can, [&](bool begin) {
    if (begin) mps2::start_timer();
    else counts = mps2::timer_counts();
  });
  mps2::print("frames ", can.count());
  mps2::print(" ticks ", r.ticks);
  mps2::print(" commands ", can.sent());
  mps2::print(" ", can.sent_hash(), true);
  mps2::print(" actions ", r.action_hash, true);
  mps2::write("\n");
  mps2::print("instructions-per-tick ", r.ticks == 0 ? 0 : counts * mps2::kInstructionsPerTimerCount / r.ticks);
  mps2::print(" stack-bytes ", mps2::stack_used_bytes());
  mps2::write("\n");
  return 0;
}
