// PD with the ±10 N·m servo limit: exact saturation, and no input ever leaves the limit.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "boogie/core/pd.hpp"

namespace boogie::core {
namespace {

constexpr double kLimit = robot::kServoTorqueLimit_Nm;

TEST(Pd, IsTheThesisLawWithTheSignConverted) {
  bool fault = false;
  // Table 5.2 hip: Kp = −5, Kd = −3 on (measured − reference) equals +5, +3 on (reference − measured).
  const double tau = pd_torque_Nm(5.0, 3.0, 0.2, 0.1, 0.5, 0.3, &fault);
  EXPECT_NEAR(tau, -5.0 * (0.1 - 0.2) + -3.0 * (0.3 - 0.5), 1e-12);
  EXPECT_FALSE(fault);
}

template <class T>
void expect_exact_saturation() {
  bool fault = false;
  EXPECT_EQ(pd_torque_Nm<T>(from_double<T>(5.0), from_double<T>(3.0), from_double<T>(3.0), T{}, T{}, T{}, &fault), from_double<T>(kLimit));
  EXPECT_EQ(pd_torque_Nm<T>(from_double<T>(5.0), from_double<T>(3.0), from_double<T>(-3.0), T{}, T{}, T{}, &fault), from_double<T>(-kLimit));
  EXPECT_EQ(pd_torque_Nm<T>(from_double<T>(5.0), from_double<T>(3.0), T{}, T{}, from_double<T>(100.0), T{}, &fault), from_double<T>(kLimit));
  // Just inside the limit is passed through unchanged.
  EXPECT_EQ(pd_torque_Nm<T>(from_double<T>(5.0), T{}, from_double<T>(1.5), T{}, T{}, T{}, &fault), from_double<T>(7.5));
  EXPECT_FALSE(fault);
}

TEST(Pd, SaturatesExactlyAtTenNewtonMetresInFloat) { expect_exact_saturation<float>(); }
TEST(Pd, SaturatesExactlyAtTenNewtonMetresInFixed) { expect_exact_saturation<Q7_24>(); }

TEST(Pd, NonFiniteInputGivesTheSafeZeroTorqueAndAFault) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (int which = 0; which < 4; ++which) {
    for (float bad : {nan, inf, -inf}) {
      std::array<float, 4> in{0.1f, 0.2f, 0.3f, 0.4f};
      in[static_cast<std::size_t>(which)] = bad;
      bool fault = false;
      EXPECT_EQ(pd_torque_Nm(5.0f, 3.0f, in[0], in[1], in[2], in[3], &fault), 0.0f);
      EXPECT_TRUE(fault);
    }
  }
}

// Property: whatever the inputs, |τ| <= 10 N·m.
TEST(Pd, FuzzedFloatInputsNeverLeaveTheLimit) {
  std::mt19937 rng(7);
  const std::array<float, 10> specials{std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                                       -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::max(),
                                       -std::numeric_limits<float>::max(), std::numeric_limits<float>::denorm_min(),
                                       1e30f, -1e30f, 0.0f, -0.0f};
  std::uniform_int_distribution<int> pick(0, 3);
  std::uniform_int_distribution<std::uint32_t> bits;
  auto draw = [&]() -> float {
    switch (pick(rng)) {
      case 0: return specials[bits(rng) % specials.size()];
      case 1: return std::bit_cast<float>(bits(rng));  // any bit pattern, NaNs included
      default: return std::ldexp(static_cast<float>(bits(rng) % 2001) / 1000.0f - 1.0f, static_cast<int>(bits(rng) % 80) - 20);
    }
  };
  for (int n = 0; n < 200000; ++n) {
    bool fault = false;
    const float kp = std::abs(draw());
    const float kd = std::abs(draw());
    const float tau = pd_torque_Nm(kp, kd, draw(), draw(), draw(), draw(), &fault);
    ASSERT_TRUE(std::isfinite(tau));
    ASSERT_LE(std::abs(tau), static_cast<float>(kLimit));
  }
}

TEST(Pd, FuzzedFixedInputsNeverLeaveTheLimitOrWrap) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::int32_t> raw(std::numeric_limits<std::int32_t>::min(),
                                                  std::numeric_limits<std::int32_t>::max());
  for (int n = 0; n < 200000; ++n) {
    bool fault = false;
    const auto draw = [&] { return Q7_24::from_raw(raw(rng)); };
    const Q7_24 a = draw();
    const Q7_24 b = draw();
    const Q7_24 kp = a < Q7_24{} ? -a : a;
    const Q7_24 kd = b < Q7_24{} ? -b : b;
    const Q7_24 q_ref = draw();
    const Q7_24 q = draw();
    const Q7_24 tau = pd_torque_Nm(kp, kd, q_ref, q, draw(), draw(), &fault);
    ASSERT_LE(std::abs(tau.to_double()), kLimit);
    // Saturation keeps the sign: a large positive position error with no velocity term pushes +.
    if (Q7_24::from_int(1) < kp && Q7_24::from_int(64) < q_ref && q < Q7_24::from_int(-64)) {
      ASSERT_EQ(pd_torque_Nm(kp, Q7_24{}, q_ref, q, Q7_24{}, Q7_24{}, &fault), from_double<Q7_24>(kLimit));
    }
  }
}

}  // namespace
}  // namespace boogie::core
