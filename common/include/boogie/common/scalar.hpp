// The number types the portable core is written over, and the few operations that differ between
// them. Core code is templated on `Scalar T` and uses only +, -, *, /, comparisons and these.
#pragma once

#include <concepts>
#include <type_traits>

#include "boogie/common/fixed.hpp"

namespace boogie {

template <class T>
struct ScalarOps;

template <>
struct ScalarOps<float> {
  static constexpr float from_double(double v) { return static_cast<float>(v); }
  static constexpr float from_int(int v) { return static_cast<float>(v); }
  static constexpr double to_double(float v) { return static_cast<double>(v); }
  static constexpr bool is_finite(float v) { return __builtin_isfinite(v); }
  /// Largest integer not above v; NaN gives 0 and |v| beyond 1e9 is clamped there (no UB).
  static constexpr int floor_to_int(float v) {
    if (!(v > -1e9f && v < 1e9f)) return v >= 1e9f ? 1000000000 : (v <= -1e9f ? -1000000000 : 0);
    const int i = static_cast<int>(v);
    return static_cast<float>(i) > v ? i - 1 : i;
  }
  /// Correctly rounded IEEE square root (one VSQRT.F32 / SQRTSS); negative input gives 0.
  static float sqrt(float v) { return v > 0.0f ? __builtin_sqrtf(v) : 0.0f; }
};

/// Double is for desktop code and for configuration set-up in the core, never for the tick.
template <>
struct ScalarOps<double> {
  static constexpr double from_double(double v) { return v; }
  static constexpr double from_int(int v) { return static_cast<double>(v); }
  static constexpr double to_double(double v) { return v; }
  static constexpr bool is_finite(double v) { return __builtin_isfinite(v); }
  static constexpr int floor_to_int(double v) {
    if (!(v > -1e9 && v < 1e9)) return v >= 1e9 ? 1000000000 : (v <= -1e9 ? -1000000000 : 0);
    const int i = static_cast<int>(v);
    return static_cast<double>(i) > v ? i - 1 : i;
  }
  static double sqrt(double v) { return v > 0.0 ? __builtin_sqrt(v) : 0.0; }
};

template <int F>
struct ScalarOps<Fixed<F>> {
  using T = Fixed<F>;
  static constexpr T from_double(double v) { return T::from_double(v); }
  static constexpr T from_int(int v) { return T::from_int(v); }
  static constexpr double to_double(T v) { return v.to_double(); }
  static constexpr bool is_finite(T) { return true; }
  static constexpr int floor_to_int(T v) { return v.floor_to_int(); }
  /// Bit-by-bit integer square root of raw·2^F, rounded down; 32 fixed iterations.
  /// Negative input gives 0 and counts a saturation event.
  static constexpr T sqrt(T v) {
    if (v.raw() <= 0) {
      if (v.raw() < 0 && !std::is_constant_evaluated()) FixedEvents::count();
      return T{};
    }
    std::uint64_t n = static_cast<std::uint64_t>(v.raw()) << F;
    std::uint64_t root = 0;
    std::uint64_t bit = std::uint64_t{1} << 62;
    for (int i = 0; i < 32; ++i) {
      if (n >= root + bit) {
        n -= root + bit;
        root = (root >> 1) + bit;
      } else {
        root >>= 1;
      }
      bit >>= 2;
    }
    return T::from_raw(static_cast<typename T::Raw>(root));
  }
};

template <class T>
concept Scalar = requires(T a, T b) {
  { a + b } -> std::convertible_to<T>;
  { a * b } -> std::convertible_to<T>;
  { a / b } -> std::convertible_to<T>;
  { a < b } -> std::convertible_to<bool>;
  { ScalarOps<T>::from_double(1.0) } -> std::convertible_to<T>;
};

/// A compile-time constant in the number type: `lit<T>(0.5)`. consteval, so double arithmetic
/// can never reach the tick through it (double is software-emulated on the Cortex-M4F).
template <Scalar T>
consteval T lit(double v) {
  return ScalarOps<T>::from_double(v);
}
/// A run-time conversion from double, for set-up code and desktop tools, not for the tick.
template <Scalar T>
constexpr T from_double(double v) {
  return ScalarOps<T>::from_double(v);
}
/// An integer in the number type, without passing through double (soft-float on the MCU).
template <Scalar T>
constexpr T from_int(int v) {
  return ScalarOps<T>::from_int(v);
}
template <Scalar T>
constexpr double to_double(T v) {
  return ScalarOps<T>::to_double(v);
}
template <Scalar T>
constexpr bool is_finite(T v) {
  return ScalarOps<T>::is_finite(v);
}
template <Scalar T>
T sqrt(T v) {
  return ScalarOps<T>::sqrt(v);
}
/// The number type the CPG runs in next to control type T. Oscillators need resolution more than
/// range (phase accuracy over minutes); PD needs range. Float serves both; Q7.24 pairs with Q4.27.
template <class T>
struct CpgNumber {
  using type = T;
};
template <>
struct CpgNumber<Fixed<24>> {
  using type = Fixed<27>;
};
template <class T>
using cpg_number_t = typename CpgNumber<T>::type;

/// Converts between number types: identity, a fixed-point rescale (shifts), or via double.
template <Scalar To, Scalar From>
constexpr To scalar_cast(From v) {
  if constexpr (std::is_same_v<To, From>) {
    return v;
  } else if constexpr (requires { v.template rescale<To::kFracBits>(); }) {
    return v.template rescale<To::kFracBits>();
  } else {
    return ScalarOps<To>::from_double(ScalarOps<From>::to_double(v));
  }
}

template <Scalar T>
constexpr T abs(T v) {
  return v < T{} ? -v : v;
}
template <Scalar T>
constexpr T clamp(T v, T lo, T hi) {
  return v < lo ? lo : (hi < v ? hi : v);
}
template <Scalar T>
constexpr T min(T a, T b) {
  return b < a ? b : a;
}
template <Scalar T>
constexpr T max(T a, T b) {
  return a < b ? b : a;
}

}  // namespace boogie
