// The CMSDK APB timer 0 of the mps2 boards (0x40000000), a 32-bit down-counter at the 25 MHz
// peripheral clock. Under QEMU's -icount shift=0 one instruction takes 1 ns of virtual time, so a
// timer count is 40 instructions: the deterministic cost measure (QEMU has no DWT cycle counter).
#pragma once

#include <cstdint>

namespace boogie::mps2 {

struct ApbTimer {
  volatile std::uint32_t ctrl;
  volatile std::uint32_t value;
  volatile std::uint32_t reload;
  volatile std::uint32_t intstatus;
};

inline ApbTimer& timer0() { return *reinterpret_cast<ApbTimer*>(0x40000000U); }

inline constexpr std::uint32_t kInstructionsPerTimerCount = 40;  // 25 MHz at 1 ns per instruction

/// Starts the timer free-running from its top.
inline void start_timer() {
  ApbTimer& t = timer0();
  t.ctrl = 0;
  t.reload = 0xFFFFFFFFU;
  t.value = 0xFFFFFFFFU;
  t.ctrl = 1;  // enable
}

/// Counts since start_timer() (it counts down).
inline std::uint32_t timer_counts() { return 0xFFFFFFFFU - timer0().value; }

}  // namespace boogie::mps2
