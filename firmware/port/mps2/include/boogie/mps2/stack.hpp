// The stack's high-water mark, measured by painting: the reset handler fills the free RAM below
// the stack (from the end of .bss) with a pattern before main() runs; the deepest word no longer
// holding it is as far as the stack ever reached.
#pragma once

#include <cstdint>

extern "C" std::uint32_t _ebss, _estack;

namespace boogie::mps2 {

inline constexpr std::uint32_t kStackPaint = 0x5AC4ED11U;

/// Bytes of stack used so far, at most: from the top of RAM down to the deepest overwritten word.
inline std::uint32_t stack_used_bytes() {
  const std::uint32_t* p = &_ebss;
  while (p < &_estack && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_estack) - reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace boogie::mps2
