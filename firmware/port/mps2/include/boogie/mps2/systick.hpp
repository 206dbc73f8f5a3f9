// The Cortex-M SysTick as the firmware's 1 kHz tick: an interrupt every millisecond of the
// 25 MHz processor clock. The handler (SysTick_Handler, in the application) counts; the loop
// sleeps until the count moves.
#pragma once

#include <cstdint>

namespace boogie::mps2 {

inline constexpr std::uint32_t kCpuClock_Hz = 25'000'000;

struct SysTick {
  volatile std::uint32_t ctrl;
  volatile std::uint32_t load;
  volatile std::uint32_t value;
  volatile std::uint32_t calib;
};

inline SysTick& systick() { return *reinterpret_cast<SysTick*>(0xE000E010U); }

/// Starts the tick interrupt at `rate_hz` of the processor clock.
inline void start_systick(std::uint32_t rate_hz) {
  SysTick& s = systick();
  s.ctrl = 0;
  s.load = kCpuClock_Hz / rate_hz - 1U;
  s.value = 0;
  s.ctrl = 0x7U;  // enable, interrupt, processor clock
}

/// Sleeps until `*count` differs from `seen` (an interrupt handler moves it), without missing
/// an interrupt that comes between the look and the sleep: interrupts are masked around the
/// look, and WFI wakes on one pending while masked.
inline void sleep_until_changed(const volatile std::uint32_t* count, std::uint32_t seen) {
  for (;;) {
    asm volatile("cpsid i" ::: "memory");
    if (*count != seen) break;
    asm volatile("wfi" ::: "memory");
    asm volatile("cpsie i" ::: "memory");
  }
  asm volatile("cpsie i" ::: "memory");
}

}  // namespace boogie::mps2
