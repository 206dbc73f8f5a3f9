// Physical values to the protocol's integer fields and back: round to the nearest count,
// saturate at the field's range (never wrap), NaN to 0. Every node — the firmware's, the plant's,
// on whatever bus — quantises with these, so they all see the same numbers.
#pragma once

#include <cstdint>
#include <limits>
#include <type_traits>

#include "boogie/common/can/protocol.hpp"
#include "boogie/common/robot.hpp"

namespace boogie::can {

/// round(v / lsb) clamped to [lo, hi]; NaN gives 0. Computed in F (float on the MCU: no
/// soft-double), so every caller of one number type gets the same counts.
template <class Int, class F>
constexpr Int quantize(F v, F lsb, Int lo = std::numeric_limits<Int>::min(), Int hi = std::numeric_limits<Int>::max()) {
  const F q = v / lsb;
  if (!(q == q)) return Int{0};
  if (q <= static_cast<F>(lo)) return lo;
  if (q >= static_cast<F>(hi)) return hi;
  using Wide = std::conditional_t<(sizeof(Int) < 4), std::int32_t, std::int64_t>;
  const F r = q >= F{0} ? q + F{0.5} : q - F{0.5};
  return static_cast<Int>(static_cast<Wide>(r));
}

template <class Int>
constexpr double dequantize(Int raw, double lsb) {
  return static_cast<double>(raw) * lsb;
}

/// A torque command: also clamped to the servo limit ±kServoTorqueLimit_Nm.
template <class F>
constexpr std::int16_t torque_command(F tau_Nm) {
  constexpr auto kLimit = static_cast<std::int16_t>(robot::kServoTorqueLimit_Nm / kTorqueLsb_Nm + 0.5);
  return quantize<std::int16_t>(tau_Nm, static_cast<F>(kTorqueLsb_Nm), static_cast<std::int16_t>(-kLimit), kLimit);
}

}  // namespace boogie::can
