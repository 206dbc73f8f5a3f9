// The host side of the host/MCU comparison: the same sequence, the same hashes.
#include <cstdio>

#include "tick_sequence.hpp"

int main() {
  static boogie::mcu_test::Firmware fw;
  const auto r = boogie::mcu_test::run(fw, 10000, [](bool) {});
  std::printf("float %x fixed %x\n", r.float_hash, r.fixed_hash);
  return 0;
}
