// Bounded-error transcendental approximations, checked against libm in double, float and fixed.
#include <cmath>

#include <gtest/gtest.h>

#include "boogie/common/math.hpp"

namespace boogie::math {
namespace {

/// Worst error of f<T> against the double reference over a sweep.
template <class T, class F, class R>
double worst_error(double lo, double hi, int n, F f, R reference) {
  double worst = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double x = lo + (hi - lo) * i / n;
    worst = std::max(worst, std::abs(to_double(f(from_double<T>(x))) - reference(to_double(from_double<T>(x)))));
  }
  return worst;
}

TEST(Math, SinCosErrorBounds) {
  const auto s = [](auto x) { return sin_cos(x).sin; };
  const auto c = [](auto x) { return sin_cos(x).cos; };
  const auto ss = [](double x) { return std::sin(x); };
  const auto cs = [](double x) { return std::cos(x); };
  EXPECT_LT((worst_error<double>(-20.0, 20.0, 100000, s, ss)), 2e-9);
  EXPECT_LT((worst_error<double>(-20.0, 20.0, 100000, c, cs)), 2e-9);
  EXPECT_LT((worst_error<float>(-7.0, 7.0, 100000, s, ss)), 1e-6);
  EXPECT_LT((worst_error<Q4_27>(-7.0, 7.0, 100000, s, ss)), 1e-7);
  EXPECT_LT((worst_error<Q4_27>(-7.0, 7.0, 100000, c, cs)), 1e-7);
  EXPECT_LT((worst_error<Q7_24>(-7.0, 7.0, 100000, c, cs)), 5e-7);
}

TEST(Math, Atan2ErrorBoundsInEveryQuadrant) {
  for (int k = 0; k < 3600; ++k) {
    const double a = -M_PI + 2.0 * M_PI * (k + 0.5) / 3600.0;
    for (double r : {0.05, 1.0, 3.0}) {
      const double x = r * std::cos(a);
      const double y = r * std::sin(a);
      ASSERT_NEAR(atan2(y, x), std::atan2(y, x), 3e-9);
      ASSERT_NEAR(to_double(atan2(from_double<Q4_27>(y), from_double<Q4_27>(x))), std::atan2(y, x), 2e-7);
      ASSERT_NEAR(static_cast<double>(atan2(static_cast<float>(y), static_cast<float>(x))), std::atan2(y, x), 1e-6);
    }
  }
  EXPECT_EQ(atan2(0.0, 0.0), 0.0);
  EXPECT_NEAR(atan2(0.0, -1.0), M_PI, 1e-12);
}

TEST(Math, ExpNegAndSigmoidErrorBounds) {
  const auto e = [](auto u) { return exp_neg(u); };
  const auto er = [](double u) { return std::exp(-u); };
  EXPECT_LT((worst_error<double>(0.0, 15.9, 100000, e, er)), 2e-9);   // the series: relative error < 1e-9, e^-u <= 1
  EXPECT_LT((worst_error<double>(15.95, 30.0, 1000, e, er)), 1.2e-7);  // past 23·ln2 it returns 0: e^-u itself
  EXPECT_LT((worst_error<Q4_27>(0.0, 15.9, 100000, e, er)), 2e-7);
  const auto sg = [](auto z) { return sigmoid(z); };
  const auto sr = [](double z) { return 1.0 / (1.0 + std::exp(-z)); };
  EXPECT_LT((worst_error<double>(-40.0, 40.0, 100000, sg, sr)), 1.3e-7);
  EXPECT_LT((worst_error<float>(-40.0, 40.0, 100000, sg, sr)), 3e-7);
  EXPECT_LT((worst_error<Q4_27>(-15.0, 15.0, 100000, sg, sr)), 2e-7);
  // For a gain that does not fit Q4.27 (a = 50), via √a.
  const double a = 50.0;
  for (double s = -1.0; s <= 1.0; s += 0.001) {
    const auto q = sigmoid_of_product(from_double<Q4_27>(std::sqrt(a)), from_double<Q4_27>(s), from_double<Q4_27>(15.9 / a));
    ASSERT_NEAR(q.to_double(), sr(a * from_double<Q4_27>(s).to_double()), 3e-7) << s;
  }
}

TEST(Math, WrapIntoOneTurn) {
  EXPECT_NEAR(wrap_two_pi(-0.5), 2.0 * M_PI - 0.5, 1e-12);
  EXPECT_NEAR(wrap_two_pi(7.0), 7.0 - 2.0 * M_PI, 1e-12);
  EXPECT_NEAR(wrap_unit(-0.25), 0.75, 1e-12);
  EXPECT_NEAR(wrap_unit(3.5), 0.5, 1e-12);
  EXPECT_LT(to_double(wrap_unit(from_double<Q4_27>(-1e-9))), 1.0);
}

}  // namespace
}  // namespace boogie::math
