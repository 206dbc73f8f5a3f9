// FNV-1a, 32 bit, over bytes: how the firmware image and the MCU tests fingerprint what they
// compare with the host (actions, frames, targets).
#pragma once

#include <cstddef>
#include <cstdint>

namespace boogie::mps2 {

struct Fnv1a {
  std::uint32_t h = 2166136261U;
  void add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 16777619U;
  }
};

}  // namespace boogie::mps2
