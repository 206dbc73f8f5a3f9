// Saturating fixed-point numbers: a signed 32-bit raw value with FracBits fractional bits and
// 64-bit intermediates. Nothing here has undefined behaviour: every operation that would leave the
// representable range saturates to ±max() instead of wrapping, and bumps a global event counter.
//
// Range and resolution of the default format, Q7.24 (`Fixed<24>`): ±127.99999994, step 5.96e-8.
// Rounding: multiply, divide and conversion from double round to nearest (ties towards +inf).
// The raw range is symmetric, [-INT32_MAX, INT32_MAX], so negation never overflows.
#pragma once

#include <atomic>
#include <compare>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace boogie {

/// Counts every saturation (overflow, division by zero, NaN or out-of-range conversion) of any
/// Fixed operation since start or the last reset. Diagnostic only: it never affects results.
/// Relaxed atomic so concurrent users are race-free; it is touched only on a saturation.
class FixedEvents {
 public:
  static std::uint32_t saturations() { return counter().load(std::memory_order_relaxed); }
  static void reset() { counter().store(0, std::memory_order_relaxed); }
  static void count() { counter().fetch_add(1, std::memory_order_relaxed); }

 private:
  static std::atomic<std::uint32_t>& counter() {
    static std::atomic<std::uint32_t> n{0};
    return n;
  }
};

template <int FracBits>
class Fixed {
  static_assert(FracBits > 0 && FracBits < 31, "Fixed needs 1..30 fractional bits");

 public:
  using Raw = std::int32_t;
  static constexpr int kFracBits = FracBits;
  static constexpr Raw kRawOne = Raw{1} << FracBits;
  static constexpr Raw kRawMax = std::numeric_limits<Raw>::max();

  constexpr Fixed() = default;

  static constexpr Fixed from_raw(Raw raw) {
    Fixed f;
    f.raw_ = raw < -kRawMax ? -kRawMax : raw;
    return f;
  }
  static constexpr Fixed max() { return from_raw(kRawMax); }
  static constexpr Fixed lowest() { return from_raw(-kRawMax); }
  /// The smallest positive value, 2^-FracBits.
  static constexpr Fixed epsilon() { return from_raw(1); }

  /// Nearest representable value. NaN gives 0, out of range gives ±max(); both count an event.
  static constexpr Fixed from_double(double v) {
    if (v != v) return saturated(0);
    const double scaled = v * static_cast<double>(kRawOne);
    if (scaled >= static_cast<double>(kRawMax)) return saturated(kRawMax);
    if (scaled <= -static_cast<double>(kRawMax)) return saturated(-kRawMax);
    return from_raw(static_cast<Raw>(scaled >= 0.0 ? scaled + 0.5 : scaled - 0.5));
  }
  static constexpr Fixed from_int(int v) { return from_wide(static_cast<std::int64_t>(v) << FracBits); }

  constexpr Raw raw() const { return raw_; }
  constexpr double to_double() const { return static_cast<double>(raw_) / static_cast<double>(kRawOne); }
  constexpr float to_float() const { return static_cast<float>(to_double()); }
  /// The same value in another format: exact when gaining fraction bits (saturating if the range
  /// shrinks), rounded to nearest when losing them.
  template <int G>
  constexpr Fixed<G> rescale() const {
    if constexpr (G >= FracBits) {
      return Fixed<G>::from_wide(static_cast<std::int64_t>(raw_) * (std::int64_t{1} << (G - FracBits)));
    } else {
      constexpr int kShift = FracBits - G;
      return Fixed<G>::from_wide((static_cast<std::int64_t>(raw_) + (std::int64_t{1} << (kShift - 1))) >> kShift);
    }
  }

  /// Largest integer not above the value.
  constexpr int floor_to_int() const { return static_cast<int>(raw_ >> FracBits); }

  friend constexpr Fixed operator+(Fixed a, Fixed b) {
    return from_wide(static_cast<std::int64_t>(a.raw_) + b.raw_);
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) {
    return from_wide(static_cast<std::int64_t>(a.raw_) - b.raw_);
  }
  friend constexpr Fixed operator-(Fixed a) { return from_raw(-a.raw_); }
  friend constexpr Fixed operator*(Fixed a, Fixed b) {
    const std::int64_t p = static_cast<std::int64_t>(a.raw_) * b.raw_;  // |p| < 2^62
    return from_wide((p + (std::int64_t{1} << (FracBits - 1))) >> FracBits);
  }
  /// Division by zero saturates towards the dividend's sign (0/0 gives 0) and counts an event.
  friend constexpr Fixed operator/(Fixed a, Fixed b) {
    if (b.raw_ == 0) return saturated(a.raw_ > 0 ? kRawMax : (a.raw_ < 0 ? -kRawMax : 0));
    const std::int64_t num = static_cast<std::int64_t>(a.raw_) * kRawOne;  // |num| < 2^61
    const std::int64_t den = b.raw_;
    std::int64_t q = num / den;  // truncates towards zero
    const std::int64_t r = num % den;
    // Round to nearest: step away from zero when the remainder is at least half the divisor.
    if (2 * (r < 0 ? -r : r) >= (den < 0 ? -den : den)) q += (num < 0) == (den < 0) ? 1 : -1;
    return from_wide(q);
  }

  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) { return *this = *this / b; }

  friend constexpr auto operator<=>(Fixed a, Fixed b) = default;
  friend constexpr bool operator==(Fixed a, Fixed b) = default;

 private:
  template <int>
  friend class Fixed;

  static constexpr Fixed saturated(Raw raw) {
    if (!std::is_constant_evaluated()) FixedEvents::count();
    return from_raw(raw);
  }
  static constexpr Fixed from_wide(std::int64_t v) {
    if (v > kRawMax) return saturated(kRawMax);
    if (v < -kRawMax) return saturated(-kRawMax);
    return from_raw(static_cast<Raw>(v));
  }

  Raw raw_ = 0;
};

/// The firmware's control format, Q7.24: range ±128 covers PD terms before the 10 N·m clamp
/// (Kd·Δq̇ reaches 40 N·m when a joint is knocked), resolution 6e-8 rad.
using Q7_24 = Fixed<24>;
/// The CPG's format, Q4.27: range ±16 holds r² at μ = 3.5; resolution 7.5e-9 puts the per-step
/// phase advance ω·dt ≈ 0.0126 rad within 3e-7 of its value, so the phase stays within 3e-4 rad
/// of exact over a minute. In Q7.24 that error is 5e-6 and the phase drifts 4e-3 rad a minute.
using Q4_27 = Fixed<27>;

}  // namespace boogie
