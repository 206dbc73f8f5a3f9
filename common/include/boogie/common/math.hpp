// Transcendental functions for the portable core, written once over `Scalar T` so float and
// fixed-point run the same algorithm. Each uses range reduction plus a truncated series; the
// error bounds below hold in exact arithmetic and are checked (with rounding) in
// tests/unit/common/math_test.cpp. Cost is a fixed number of operations: no loops over data.
#pragma once

#include <array>

#include "boogie/common/scalar.hpp"

namespace boogie::math {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;
inline constexpr double kHalfPi = 0.5 * kPi;
inline constexpr double kLn2 = 0.69314718055994530942;

template <Scalar T>
struct SinCos {
  T sin;
  T cos;
};

/// sin and cos of any angle [rad] with |theta| < 1e6. Reduction to [-π/4, π/4] by quarter turns,
/// then series to x^9 (sin) and x^10 (cos): series error < 2e-9.
template <Scalar T>
constexpr SinCos<T> sin_cos(T theta_rad) {
  const T quarters = theta_rad * lit<T>(1.0 / kHalfPi) + lit<T>(0.5);
  const int q = ScalarOps<T>::floor_to_int(quarters);
  // Split π/2 in two parts so the reduction stays accurate for a few turns in low precision.
  const T qt = from_int<T>(q);
  const T r = (theta_rad - qt * lit<T>(1.5707963705062866)) - qt * lit<T>(-4.3711388286737929e-8);
  const T r2 = r * r;
  const T s = r * (lit<T>(1.0) +
                   r2 * (lit<T>(-1.0 / 6) +
                         r2 * (lit<T>(1.0 / 120) + r2 * (lit<T>(-1.0 / 5040) + r2 * lit<T>(1.0 / 362880)))));
  const T c = lit<T>(1.0) +
              r2 * (lit<T>(-0.5) +
                    r2 * (lit<T>(1.0 / 24) +
                          r2 * (lit<T>(-1.0 / 720) + r2 * (lit<T>(1.0 / 40320) + r2 * lit<T>(-1.0 / 3628800)))));
  switch (q & 3) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}

/// sin and cos of a small angle, |theta| <= 1/4 rad (a per-step phase advance), by the series to
/// x^7 (sin) and x^8 (cos) with no reduction: series error < 1.1e-11. Larger angles go to sin_cos.
template <Scalar T>
constexpr SinCos<T> sin_cos_small(T theta_rad) {
  if (lit<T>(0.25) < abs(theta_rad)) return sin_cos(theta_rad);
  const T r = theta_rad;
  const T r2 = r * r;
  const T s = r * (lit<T>(1.0) + r2 * (lit<T>(-1.0 / 6) + r2 * (lit<T>(1.0 / 120) + r2 * lit<T>(-1.0 / 5040))));
  const T c = lit<T>(1.0) + r2 * (lit<T>(-0.5) + r2 * (lit<T>(1.0 / 24) + r2 * (lit<T>(-1.0 / 720) + r2 * lit<T>(1.0 / 40320))));
  return {s, c};
}

/// atan(t) for t in [0, 1]. Reduced to |u| <= tan(π/12) by atan(t) = π/6 + atan((√3t-1)/(t+√3)),
/// then the odd series to u^11: series error < 3e-9.
template <Scalar T>
constexpr T atan_unit(T t) {
  constexpr double kTanPi12 = 0.26794919243112270;  // 2 - √3
  constexpr double kSqrt3 = 1.7320508075688772;
  T base{};
  T u = t;
  if (lit<T>(kTanPi12) < t) {
    base = lit<T>(kPi / 6);
    u = (t * lit<T>(kSqrt3) - lit<T>(1.0)) / (t + lit<T>(kSqrt3));
  }
  const T u2 = u * u;
  const T series =
      u * (lit<T>(1.0) +
           u2 * (lit<T>(-1.0 / 3) +
                 u2 * (lit<T>(1.0 / 5) + u2 * (lit<T>(-1.0 / 7) + u2 * (lit<T>(1.0 / 9) + u2 * lit<T>(-1.0 / 11))))));
  return base + series;
}

/// Angle of (x, y) in (-π, π]; (0, 0) gives 0. Series error < 3e-9 rad.
template <Scalar T>
constexpr T atan2(T y, T x) {
  const T ax = abs(x);
  const T ay = abs(y);
  if (ax == T{} && ay == T{}) return T{};
  const bool steep = ax < ay;
  T a = steep ? atan_unit(ax / ay) : atan_unit(ay / ax);
  if (steep) a = lit<T>(kHalfPi) - a;
  if (x < T{}) a = lit<T>(kPi) - a;
  return y < T{} ? -a : a;
}

/// Wraps an angle into [0, 2π). Valid for |theta| < 1e6 rad.
template <Scalar T>
constexpr T wrap_two_pi(T theta_rad) {
  const int turns = ScalarOps<T>::floor_to_int(theta_rad * lit<T>(1.0 / kTwoPi));
  T r = theta_rad - from_int<T>(turns) * lit<T>(kTwoPi);
  if (r < T{}) r += lit<T>(kTwoPi);
  if (!(r < lit<T>(kTwoPi))) r -= lit<T>(kTwoPi);
  return r;
}

/// Wraps a fraction of a cycle into [0, 1).
template <Scalar T>
constexpr T wrap_unit(T cycles) {
  T r = cycles - from_int<T>(ScalarOps<T>::floor_to_int(cycles));
  if (r < T{}) r += lit<T>(1.0);
  if (!(r < lit<T>(1.0))) r -= lit<T>(1.0);
  return r;
}

/// e^-u for u >= 0 (negative u is taken as 0). u = 2m·ln2 + k·ln2/4 + r with r in [0, ln2/4):
/// 2^-2m and 2^-k/4 from tables, e^-r by its series to r^6: relative error < 1e-9. Returns 0 for
/// u >= 23·ln2 (≈15.9), where e^-u < 1.2e-7. Every intermediate stays below 16 (fits Q4.27).
template <Scalar T>
constexpr T exp_neg(T u) {
  constexpr int kMaxHalvings = 23;  // 23·ln2 ≈ 15.9 fits Q4.27
  if (u < T{}) u = T{};
  if (lit<T>(kMaxHalvings * kLn2) <= u) return T{};
  const int m = ScalarOps<T>::floor_to_int(u * lit<T>(0.5 / kLn2));  // 0..11
  T r = u - from_int<T>(m) * lit<T>(2.0 * kLn2);                     // [0, 2·ln2)
  int k = ScalarOps<T>::floor_to_int(r * lit<T>(4.0 / kLn2));        // 0..7
  k = k < 0 ? 0 : (k > 7 ? 7 : k);
  r -= from_int<T>(k) * lit<T>(0.25 * kLn2);
  T series = lit<T>(1.0 / 720);
  series = lit<T>(-1.0 / 120) + r * series;
  series = lit<T>(1.0 / 24) + r * series;
  series = lit<T>(-1.0 / 6) + r * series;
  series = lit<T>(0.5) + r * series;
  series = lit<T>(-1.0) + r * series;
  series = lit<T>(1.0) + r * series;
  constexpr auto kPow4Neg = [] {  // 2^-2m
    std::array<T, kMaxHalvings / 2 + 1> p{};
    double v = 1.0;
    for (auto& e : p) {
      e = from_double<T>(v);
      v *= 0.25;
    }
    return p;
  }();
  constexpr std::array<T, 8> kPowQuarterNeg{from_double<T>(1.0), from_double<T>(0.84089641525371454),
                                            from_double<T>(0.70710678118654752), from_double<T>(0.59460355750136054),
                                            from_double<T>(0.5), from_double<T>(0.42044820762685727),
                                            from_double<T>(0.35355339059327376), from_double<T>(0.29730177875068027)};
  const int idx = m < 0 ? 0 : (m > kMaxHalvings / 2 ? kMaxHalvings / 2 : m);
  return series * kPowQuarterNeg[static_cast<std::size_t>(k)] * kPow4Neg[static_cast<std::size_t>(idx)];
}

/// Logistic function 1 / (1 + e^-z), computed without overflow for any z; error < 1.2e-7.
template <Scalar T>
constexpr T sigmoid(T z) {
  const bool negative = z < T{};
  const T e = exp_neg(negative ? -z : z);
  const T denom = lit<T>(1.0) + e;
  return negative ? e / denom : lit<T>(1.0) / denom;
}

}  // namespace boogie::math

namespace boogie::math {

/// σ(a·s) for a gain a that need not fit a narrow format (a = 50 does not fit Q4.27): the caller
/// passes √a, and a·s is formed as (s·√a)·√a only where it is below 15.9, beyond which the result
/// is 0 or 1 (error < 1.2e-7). `saturation_s` = 15.9/a, computed once by the caller.
template <Scalar T>
constexpr T sigmoid_of_product(T sqrt_a, T s, T saturation_s) {
  if (saturation_s < s) return lit<T>(1.0);
  if (s < -saturation_s) return T{};
  return sigmoid((s * sqrt_a) * sqrt_a);
}

}  // namespace boogie::math

namespace boogie::math {

/// asin(v) for v in [−1, 1] (clamped), as atan2(v, √(1 − v²)): error < 3e-9 plus the square root's.
template <Scalar T>
T asin(T v) {
  const T c = clamp(v, lit<T>(-1.0), lit<T>(1.0));
  return atan2(c, sqrt(lit<T>(1.0) - c * c));
}

}  // namespace boogie::math
