// One Hopf oscillator: limit cycle, frequency switch and the stability of the integrator.
#include <cmath>

#include <gtest/gtest.h>

#include "boogie/analysis/oscillator_events.hpp"
#include "boogie/core/hopf.hpp"

namespace boogie::core {
namespace {

struct Free {
  double alpha = 300.0;
  double mu = 1.0;
  double beta = 0.5;
  double a = 50.0;
  double omega_sw = 4.0 * math::kPi;
  double dt = 0.001;
};

/// Runs one uncoupled oscillator (switch on y/r, as the default) and returns its extremes.
analysis::ExtremaDetector run(const Free& p, HopfState<double> s, double duration_s, double* final_radius) {
  analysis::ExtremaDetector d;
  const double omega_st = (1.0 - p.beta) / p.beta * p.omega_sw;
  for (int n = 0; n < static_cast<int>(duration_s / p.dt); ++n) {
    const double r = std::hypot(s.x, s.y);
    const double step = switched_step_rad(s.y / std::max(r, 1e-3), p.a, 15.9 / p.a, omega_st * p.dt, p.omega_sw * p.dt);
    s = hopf_step(s, step, p.mu * p.mu, p.alpha * p.dt, HopfState<double>{});
    if (!(std::isfinite(s.x) && std::isfinite(s.y))) {
      ADD_FAILURE() << "diverged at step " << n;
      break;
    }
    d.add((n + 1) * p.dt, s.x);
  }
  *final_radius = std::hypot(s.x, s.y);
  return d;
}

TEST(Hopf, StableAtAlpha300ForEveryAmplitudeUpToPi) {
  // Explicit Euler diverges here once α·μ²·dt > 2, i.e. μ > 0.82 at 1 ms.
  for (double mu : {0.1, 0.5, 1.0, 2.0, M_PI}) {
    for (HopfState<double> start : {HopfState<double>{0.01, 0.0}, HopfState<double>{5.0, -5.0}}) {
      Free p;
      p.mu = mu;
      double r = 0.0;
      run(p, start, 3.0, &r);
      EXPECT_NEAR(r, mu, 1e-3 * mu) << "mu " << mu;
    }
  }
}

TEST(Hopf, PeriodAndDutyFactorFollowTheSwingAndStanceFrequencies) {
  for (double beta : {0.5, 0.75, 5.0 / 6.0}) {
    Free p;
    p.beta = beta;
    double r = 0.0;
    const auto d = run(p, {1.0, 0.0}, 10.0, &r);
    const auto& m = d.maxima_s();
    ASSERT_GT(m.size(), 4U);
    const double period = (m.back() - m[1]) / static_cast<double>(m.size() - 2);
    const double omega_st = (1.0 - beta) / beta * p.omega_sw;
    // The smooth switch (a = 50) shortens the slow phase a little: 1.4% at β = 5/6.
    EXPECT_NEAR(period, M_PI / p.omega_sw + M_PI / omega_st, 0.02 * period) << "beta " << beta;
    EXPECT_NEAR(analysis::duty_factor(d, 1.0), beta, 0.02) << "beta " << beta;
  }
}

TEST(Hopf, DescendingXIsStance) {
  // With y > 0 the frequency is the stance one and x falls (thesis fig. 3.6).
  const HopfState<double> s{0.0, 1.0};
  const auto next = hopf_step(s, 0.001, 1.0, 0.3, HopfState<double>{});
  EXPECT_LT(next.x, s.x);
  EXPECT_NEAR(switched_step_rad(1.0, 50.0, 15.9 / 50.0, 2.0, 10.0), 2.0, 1e-6);
  EXPECT_NEAR(switched_step_rad(-1.0, 50.0, 15.9 / 50.0, 2.0, 10.0), 10.0, 1e-6);
}

TEST(Hopf, TimePhaseMapIsAnInverseAndSplitsTheCycleAtBeta) {
  const auto map = TimePhaseMap<double>::make(0.75);
  EXPECT_NEAR(map.cycles(M_PI), 0.75, 1e-12);  // stance ends half way round
  for (double c = 0.0; c < 1.0; c += 0.01) EXPECT_NEAR(map.cycles(map.angle_rad(c)), c, 1e-12);
}

}  // namespace
}  // namespace boogie::core
