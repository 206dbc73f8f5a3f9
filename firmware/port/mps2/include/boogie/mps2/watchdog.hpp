// The CMSDK APB watchdog of the mps2 boards (0x40008000), clocked at 25 MHz: it counts down from
// its load; at zero it raises its interrupt (the NMI) and reloads; at zero again with the
// interrupt still raised, it resets the system. Feeding it clears the interrupt and reloads.
// Its registers are locked against a runaway write between feeds.
#pragma once

#include <cstdint>

namespace boogie::mps2 {

struct ApbWatchdog {
  volatile std::uint32_t load;
  volatile std::uint32_t value;
  volatile std::uint32_t ctrl;
  volatile std::uint32_t intclr;
  volatile std::uint32_t ris;
  volatile std::uint32_t mis;
  std::uint32_t reserved[(0xC00 - 0x18) / 4];
  volatile std::uint32_t lock;
};

inline ApbWatchdog& watchdog() { return *reinterpret_cast<ApbWatchdog*>(0x40008000U); }

inline constexpr std::uint32_t kWatchdogUnlock = 0x1ACCE551U;
inline constexpr std::uint32_t kWatchdogClock_Hz = 25'000'000;

/// Starts the watchdog: the NMI after `timeout_ms` without a feed, the reset `timeout_ms` later.
inline void start_watchdog(std::uint32_t timeout_ms) {
  ApbWatchdog& w = watchdog();
  w.lock = kWatchdogUnlock;
  w.load = kWatchdogClock_Hz / 1000U * timeout_ms;
  w.ctrl = 0x3U;  // interrupt and reset enabled
  w.lock = 0;
}

inline void feed_watchdog() {
  ApbWatchdog& w = watchdog();
  w.lock = kWatchdogUnlock;
  w.intclr = 1;
  w.lock = 0;
}

}  // namespace boogie::mps2
