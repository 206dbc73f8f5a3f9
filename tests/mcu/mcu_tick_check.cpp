// The MCU side of the host/MCU comparison (QEMU mps2-an386 or -an500): runs the sequence and
// prints its hashes and the instructions a tick took (QEMU -icount shift=0), then exits 0.
#include "boogie/mps2/semihosting.hpp"
#include "boogie/mps2/timer.hpp"
#include "tick_sequence.hpp"

int main() {
  constexpr std::uint32_t kTicks = 10000;  // 10 s at 1 kHz
  std::uint32_t counts = 0;
  const auto result = boogie::mcu_test::run(kTicks, [&](bool begin) {
    if (begin) boogie::mps2::start_timer();
    else counts = boogie::mps2::timer_counts();
  });
  char a[12], b[12], c[12];
  boogie::mps2::write("float ");
  boogie::mps2::write(boogie::mps2::format(result.float_hash, a, true));
  boogie::mps2::write(" fixed ");
  boogie::mps2::write(boogie::mps2::format(result.fixed_hash, b, true));
  boogie::mps2::write(" instructions-per-tick ");
  // Both controllers and the node tick inside the timed loop: the count is for the two.
  boogie::mps2::write(boogie::mps2::format(counts * boogie::mps2::kInstructionsPerTimerCount / kTicks, c));
  boogie::mps2::write("\n");
  return 0;
}
