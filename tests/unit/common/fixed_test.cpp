// Saturating fixed point: exact where it should be, rounding to nearest, never wrapping.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "boogie/common/fixed.hpp"
#include "boogie/common/scalar.hpp"

namespace boogie {
namespace {

using Q = Q7_24;

TEST(Fixed, ConvertsToNearestAndBack) {
  EXPECT_EQ(Q::from_double(1.0).raw(), 1 << 24);
  EXPECT_EQ(Q::from_double(-0.5).raw(), -(1 << 23));
  EXPECT_EQ(Q::from_double(0.7 / (1 << 24)).raw(), 1);   // 0.7 LSB rounds up
  EXPECT_EQ(Q::from_double(-0.7 / (1 << 24)).raw(), -1);
  EXPECT_DOUBLE_EQ(Q::from_double(3.25).to_double(), 3.25);
  EXPECT_EQ(Q::from_int(-7), Q::from_double(-7.0));
}

TEST(Fixed, ArithmeticMatchesDoubleWithinHalfAStep) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  const double half_lsb = 0.5 / (1 << 24);
  for (int n = 0; n < 100000; ++n) {
    const Q a = Q::from_double(u(rng));
    const Q b = Q::from_double(u(rng));
    const double da = a.to_double();
    const double db = b.to_double();
    ASSERT_EQ((a + b).to_double(), da + db);
    ASSERT_EQ((a - b).to_double(), da - db);
    ASSERT_NEAR((a * b).to_double(), da * db, half_lsb);
    if (std::abs(db) > 0.1) {
      ASSERT_NEAR((a / b).to_double(), da / db, half_lsb * 1.0001);
    }
  }
}

TEST(Fixed, SaturatesInsteadOfWrappingAndCountsIt) {
  FixedEvents::reset();
  const Q big = Q::from_double(100.0);
  EXPECT_EQ(big + big, Q::max());
  EXPECT_EQ(-big - big, Q::lowest());
  EXPECT_EQ(big * big, Q::max());
  EXPECT_EQ(big * -big, Q::lowest());
  EXPECT_EQ(big / Q::from_double(0.01), Q::max());
  EXPECT_EQ(Q::from_double(1.0) / Q{}, Q::max());
  EXPECT_EQ(Q::from_double(-1.0) / Q{}, Q::lowest());
  EXPECT_EQ(Q{} / Q{}, Q{});
  EXPECT_EQ(Q::from_double(1e300), Q::max());
  EXPECT_EQ(Q::from_double(-std::numeric_limits<double>::infinity()), Q::lowest());
  EXPECT_EQ(Q::from_double(std::numeric_limits<double>::quiet_NaN()), Q{});
  EXPECT_EQ(FixedEvents::saturations(), 11U);
  // The raw range is symmetric, so negation of the extremes is exact.
  EXPECT_EQ(-Q::lowest(), Q::max());
  EXPECT_EQ(Q::from_raw(std::numeric_limits<std::int32_t>::min()), Q::lowest());
}

TEST(Fixed, ExtremeRawValuesNeverWrapUnderAnyOperation) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::int32_t> raw(std::numeric_limits<std::int32_t>::min(),
                                                  std::numeric_limits<std::int32_t>::max());
  for (int n = 0; n < 200000; ++n) {
    const Q a = Q::from_raw(raw(rng));
    const Q b = Q::from_raw(raw(rng));
    const double da = a.to_double();
    const double db = b.to_double();
    const double top = Q::max().to_double();
    const auto expect_saturated_like = [&](Q got, double exact) {
      const double want = std::clamp(exact, -top, top);
      ASSERT_NEAR(got.to_double(), want, 1e-6 * std::max(1.0, std::abs(want))) << da << " " << db;
    };
    expect_saturated_like(a + b, da + db);
    expect_saturated_like(a - b, da - db);
    expect_saturated_like(a * b, da * db);
    if (b.raw() != 0) {
      expect_saturated_like(a / b, da / db);
    }
  }
}

TEST(Fixed, RescaleBetweenFormatsRoundsAndSaturates) {
  const Q4_27 fine = Q4_27::from_double(1.2345678);
  EXPECT_NEAR(fine.rescale<24>().to_double(), 1.2345678, 0.5 / (1 << 24));
  EXPECT_EQ(Q::from_double(3.5).rescale<27>().to_double(), 3.5);
  EXPECT_EQ(Q::from_double(100.0).rescale<27>(), Q4_27::max());
  EXPECT_EQ((scalar_cast<Q4_27>(Q::from_double(-2.0))).to_double(), -2.0);
}

TEST(Fixed, SquareRootIsWithinOneStep) {
  for (double v : {0.0, 1e-6, 0.25, 1.0, 2.0, 9.869604401, 100.0, 127.9}) {
    EXPECT_NEAR(sqrt(Q::from_double(v)).to_double(), std::sqrt(Q::from_double(v).to_double()), 1.0 / (1 << 24)) << v;
  }
  FixedEvents::reset();
  EXPECT_EQ(sqrt(Q::from_double(-1.0)), Q{});
  EXPECT_EQ(FixedEvents::saturations(), 1U);
}

TEST(Fixed, FloorToInt) {
  EXPECT_EQ(Q::from_double(2.7).floor_to_int(), 2);
  EXPECT_EQ(Q::from_double(-2.2).floor_to_int(), -3);
  EXPECT_EQ(Q::from_double(-3.0).floor_to_int(), -3);
}

}  // namespace
}  // namespace boogie
