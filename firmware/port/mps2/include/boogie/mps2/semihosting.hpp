// Arm semihosting on the QEMU mps2 boards (run with -semihosting-config enable=on,target=native):
// text to the host's console, and SYS_EXIT_EXTENDED, which hands the program's exit status to
// QEMU's exit code. No libc: a BKPT 0xAB with the operation in r0 and its argument in r1.
#pragma once

#include <cstdint>

namespace boogie::mps2 {

inline std::uint32_t semihost(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

/// SYS_WRITE0: a NUL-terminated string to the console.
inline void write(const char* text) { semihost(0x04, text); }

/// SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit: QEMU exits with `status`.
[[noreturn]] inline void exit(int status) {
  const std::uint32_t block[2] = {0x20026U, static_cast<std::uint32_t>(status)};
  semihost(0x20, block);
  for (;;) {
  }
}

/// A decimal or hexadecimal number into `buf` (at least 12 bytes), NUL-terminated; returns buf.
inline char* format(std::uint32_t v, char* buf, bool hex = false) {
  char tmp[12];
  int n = 0;
  const std::uint32_t base = hex ? 16U : 10U;
  do {
    const std::uint32_t d = v % base;
    tmp[n++] = static_cast<char>(d < 10 ? '0' + d : 'a' + (d - 10));
    v /= base;
  } while (v != 0 && n < 11);
  for (int i = 0; i < n; ++i) buf[i] = tmp[n - 1 - i];
  buf[n] = '\0';
  return buf;
}

/// Writes `label` and then `value` (decimal, or hexadecimal).
inline void print(const char* label, std::uint32_t value, bool hex = false) {
  char buf[12];
  write(label);
  write(format(value, buf, hex));
}

}  // namespace boogie::mps2
