// The body layer phase-locks the six coxa oscillators to each gait (thesis 3.2.3-3.2.4).
#include <algorithm>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "boogie/core/joint_map.hpp"
#include "boogie/core/controller.hpp"
#include "cpg_harness.hpp"

namespace boogie::core {
namespace {

constexpr double kDt_s = 0.001;
constexpr double kLockToleranceDeg = 3.0;
constexpr double kSettle_s = 6.0;

struct LockRun {
  analysis::LockReport lock;
  std::array<double, robot::kNumLegs> duty_factor{};
};

LockRun measure(const test::CpgRecording& rec, Gait gait) {
  LockRun run;
  run.lock = analysis::measure_lock(rec.hips(), test::wanted_offsets(gait), kSettle_s, kLockToleranceDeg);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    run.duty_factor[leg] = analysis::duty_factor(rec.osc[robot::joint_index(leg, robot::Joint::kHip)], kSettle_s);
  }
  return run;
}

/// A bare Cpg stepped at 1 ms from a random state.
template <class T>
LockRun run_from_random(const CpgConfig& config, Gait gait, std::uint64_t seed, bool random_x, double duration_s) {
  Cpg<T> cpg(config, kDt_s, gait);
  test::randomise(cpg, seed, random_x);
  test::CpgRecording rec;
  CpgInput<T> input{};
  for (auto& theta : input.theta_hk_rad) theta = from_double<T>(aligned_theta_hk_rad(gait_pattern(gait).duty_factor));
  const int steps = static_cast<int>(duration_s / kDt_s);
  for (int n = 0; n < steps; ++n) {
    cpg.step(input);
    rec.add((n + 1) * kDt_s, cpg);
  }
  return measure(rec, gait);
}

/// The CPG the firmware runs, from a random state: inside the Controller, ticked at its 1 kHz and
/// stepping every cpg_ticks_per_step-th tick (250 Hz), its states read every tick (a staircase).
template <class T>
LockRun run_controller_from_random(const ControllerConfig& config, Gait gait, std::uint64_t seed, double duration_s) {
  Controller<T> controller(config, gait);
  CpgInput<T> input{from_double<T>(1.0), {}};
  for (auto& theta : input.theta_hk_rad) theta = from_double<T>(aligned_theta_hk_rad(gait_pattern(gait).duty_factor));
  controller.reset(input);
  test::randomise(controller.cpg(), seed, /*random_x=*/true);
  test::CpgRecording rec;
  const JointSensors<T> sensors{};
  const double dt_s = 1.0 / config.rate_hz;
  const int ticks = static_cast<int>(duration_s / dt_s);
  for (int n = 0; n < ticks; ++n) {
    controller.tick(sensors, input);
    rec.add((n + 1) * dt_s, controller.cpg());
  }
  return measure(rec, gait);
}

double period_s(const CpgConfig& c, Gait gait) {
  const double beta = gait_pattern(gait).duty_factor;
  const double omega_stance = (1.0 - beta) / beta * c.omega_swing_rad_s;
  return robot::kPi / c.omega_swing_rad_s + robot::kPi / omega_stance;
}

TEST(BodyLayer, EveryPatternPutsContralateralPairsHalfAPeriodApart) {
  for (Gait gait : kAllGaits) {
    const auto p = gait_pattern(gait).touchdown_offset_cycles;
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      EXPECT_NEAR(std::abs(analysis::wrap_half(p[leg] - p[robot::contralateral(leg)])), 0.5, 1e-12) << gait_name(gait);
    }
  }
}

TEST(BodyLayer, TableThreeOneIsTheOffsetsWithThetaFourFiveFlipped) {
  for (Gait gait : kAllGaits) {
    const auto p = gait_pattern(gait).touchdown_offset_cycles;
    const auto table = thesis_table_3_1_rad(gait);
    for (std::size_t e = 0; e < kNumBodyEdges; ++e) {
      const double derived = analysis::wrap_half(p[kBodyEdges[e].from] - p[kBodyEdges[e].to]);
      const double printed = analysis::wrap_half(table[e] / math::kTwoPi);
      const bool flipped = e == kEdge45 && gait != Gait::kTripod;
      EXPECT_NEAR(std::abs(analysis::wrap_half(flipped ? printed + derived : printed - derived)), 0.0, 1e-12)
          << gait_name(gait) << " edge " << e;
    }
  }
}

enum class Number { kFloat, kFixed };
enum class Runner { kBareCpgAt1ms, kController };

struct LockCase {
  Gait gait;
  Number number;
  Runner runner = Runner::kBareCpgAt1ms;
};

class DefaultCouplingLocks : public ::testing::TestWithParam<LockCase> {};

TEST_P(DefaultCouplingLocks, FromHundredRandomStatesWithinThreeDegreesAfterSixSeconds) {
  const Gait gait = GetParam().gait;
  const bool fixed = GetParam().number == Number::kFixed;
  const bool in_controller = GetParam().runner == Runner::kController;
  const ControllerConfig controller_config{};
  ASSERT_EQ(controller_config.cpg_ticks_per_step, 4U);  // the firmware's 250 Hz CPG
  const CpgConfig config = controller_config.cpg;
  const double duration_s = kSettle_s + 3.0 * period_s(config, gait);
  std::vector<double> lock_times;
  double worst_deg = 0.0;
  double worst_duty_error = 0.0;
  const double beta = gait_pattern(gait).duty_factor;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const LockRun run = in_controller ? (fixed ? run_controller_from_random<Q7_24>(controller_config, gait, seed, duration_s)
                                               : run_controller_from_random<float>(controller_config, gait, seed, duration_s))
                        : fixed ? run_from_random<Q4_27>(config, gait, seed, /*random_x=*/true, duration_s)
                                : run_from_random<float>(config, gait, seed, /*random_x=*/true, duration_s);
    ASSERT_GT(run.lock.cycles_checked, 0) << "seed " << seed;
    EXPECT_LT(run.lock.worst_error_deg, kLockToleranceDeg) << gait_name(gait) << " seed " << seed;
    EXPECT_GE(run.lock.locked_at_s, 0.0) << "seed " << seed;
    worst_deg = std::max(worst_deg, run.lock.worst_error_deg);
    lock_times.push_back(run.lock.locked_at_s);
    for (double d : run.duty_factor) {
      EXPECT_NEAR(d, beta, 0.02) << gait_name(gait) << " seed " << seed;
      worst_duty_error = std::max(worst_duty_error, std::abs(d - beta));
    }
  }
  std::sort(lock_times.begin(), lock_times.end());
  std::printf("[figure] %s default coupling (%s, %s): 100 random starts, worst lag error after 6 s %.3f deg, "
              "lock (3 deg) median %.2f s, max %.2f s, worst |duty - beta| %.4f\n",
              std::string(gait_name(gait)).c_str(), fixed ? "Q4.27" : "float",
              in_controller ? "in the controller, 250 Hz" : "bare, 1 kHz", worst_deg, lock_times[50], lock_times.back(),
              worst_duty_error);
}

INSTANTIATE_TEST_SUITE_P(BodyLayer, DefaultCouplingLocks,
                         ::testing::Values(LockCase{Gait::kTripod, Number::kFloat}, LockCase{Gait::kRipple, Number::kFloat},
                                           LockCase{Gait::kWave, Number::kFloat}, LockCase{Gait::kTripod, Number::kFixed},
                                           LockCase{Gait::kRipple, Number::kFixed}, LockCase{Gait::kWave, Number::kFixed},
                                           LockCase{Gait::kTripod, Number::kFloat, Runner::kController},
                                           LockCase{Gait::kRipple, Number::kFloat, Runner::kController},
                                           LockCase{Gait::kWave, Number::kFloat, Runner::kController},
                                           LockCase{Gait::kTripod, Number::kFixed, Runner::kController},
                                           LockCase{Gait::kRipple, Number::kFixed, Runner::kController},
                                           LockCase{Gait::kWave, Number::kFixed, Runner::kController}),
                         [](const ::testing::TestParamInfo<LockCase>& p) {
                           return std::string(gait_name(p.param.gait)) + (p.param.number == Number::kFixed ? "_fixed" : "_float") +
                                  (p.param.runner == Runner::kController ? "_controller" : "");
                         });

// Printed eq. 3.9 with the thesis' parameters: the tripod phase-locks (lags drift < 1° over four
// cycles) in at least 16 of 20 starts, with
// legs 1, 3 against 4, 6 as intended and the middle legs 2 and 5 sitting ≈16° off, as measured
// on these machines before (docs/ARCHITECTURE.md). Convergence is slow, so it runs 30 s; the
// other starts are still drifting then, or sit in another locked pattern.
TEST(BodyLayer, ThesisCouplingLocksTheTripod) {
  const CpgConfig config = CpgConfig::thesis();
  int tripod_like = 0;
  double worst_outer_deg = 0.0;
  double middle_offset_sum_deg = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Cpg<float> cpg(config, kDt_s, Gait::kTripod);
    test::randomise(cpg, seed, /*random_x=*/false);
    test::CpgRecording rec;
    const CpgInput<float> input{};
    for (int n = 0; n < 30000; ++n) {
      cpg.step(input);
      rec.add((n + 1) * kDt_s, cpg);
    }
    const auto hips = rec.hips();
    const auto wanted = test::wanted_offsets(Gait::kTripod);
    double outer_deg = 0.0;
    double middle_deg = 0.0;
    double drift_deg = 0.0;
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const auto samples = analysis::lags(hips[0]->maxima_s(), hips[leg]->maxima_s());
      ASSERT_GE(samples.size(), 10U);
      const double last = samples.back().lag_cycles;
      drift_deg = std::max(drift_deg, 360.0 * std::abs(analysis::wrap_half(last - samples[samples.size() - 5].lag_cycles)));
      const double error_deg = 360.0 * std::abs(analysis::wrap_half(last - wanted[leg]));
      (leg == 1 || leg == 4 ? middle_deg : outer_deg) = std::max(leg == 1 || leg == 4 ? middle_deg : outer_deg, error_deg);
    }
    if (drift_deg < 1.0 && outer_deg < kLockToleranceDeg && middle_deg < 20.0) {
      ++tripod_like;
      worst_outer_deg = std::max(worst_outer_deg, outer_deg);
      middle_offset_sum_deg += middle_deg;
    }
  }
  EXPECT_GE(tripod_like, 16) << "of 20 starts";
  std::printf("[figure] thesis coupling, tripod: %d/20 starts locked in the tripod grouping after 30 s; "
              "outer legs within %.2f deg, middle legs 2 and 5 off by %.1f deg on average\n",
              tripod_like, worst_outer_deg, tripod_like > 0 ? middle_offset_sum_deg / tripod_like : 0.0);
}

// What the printed coupling does to ripple and wave, with table 3.1 as printed and with θ_4^5's
// sign corrected; docs/ARCHITECTURE.md ("CPG") quotes these figures, and the test holds them:
// no start of 20 within 3° after 6 s, the best start this far off (runs are seeded, so the
// figures are exact; 1° of room for the last digit of a compiler's float code).
TEST(BodyLayer, ThesisCouplingDoesNotLockRippleOrWave) {
  struct Case {
    bool printed;
    Gait gait;
    double documented_best_deg;
  };
  for (const Case c : {Case{true, Gait::kRipple, 41.0}, Case{true, Gait::kWave, 53.0}, Case{false, Gait::kRipple, 28.0},
                       Case{false, Gait::kWave, 43.0}}) {
    CpgConfig config = CpgConfig::thesis();
    config.theta45_as_printed = c.printed;
    int locked = 0;
    double worst = 0.0;
    double best = 360.0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const LockRun run = run_from_random<float>(config, c.gait, seed, /*random_x=*/false, 10.0);
      locked += run.lock.worst_error_deg < kLockToleranceDeg ? 1 : 0;
      worst = std::max(worst, run.lock.worst_error_deg);
      best = std::min(best, run.lock.worst_error_deg);
    }
    const std::string what = std::string(gait_name(c.gait)) + (c.printed ? ", theta45 as printed" : ", theta45 sign fixed");
    EXPECT_EQ(locked, 0) << what;
    EXPECT_NEAR(best, c.documented_best_deg, 1.0) << what;
    std::printf("[figure] thesis coupling, %s: %d/20 starts within 3 deg after 6 s; lag error best %.1f deg, worst %.1f deg\n",
                what.c_str(), locked, best, worst);
  }
}

/// Instantaneous time-phase error [deg] of leg a against leg b, from their hip states. It wobbles
/// by ±3° even when locked (the sharp-switch map is approximate near the switch), so it only
/// checks the size of a kick; locking itself is measured from events.
template <class T>
double phase_error_deg(const Cpg<T>& cpg, const TimePhaseMap<double>& map, Gait gait, std::size_t a, std::size_t b) {
  const auto tau = [&](std::size_t leg) {
    const auto s = cpg.states()[robot::joint_index(leg, robot::Joint::kHip)];
    return map.cycles(math::wrap_two_pi(math::atan2(static_cast<double>(s.y), static_cast<double>(s.x))));
  };
  const auto p = gait_pattern(gait).touchdown_offset_cycles;
  // τ_a = τ_b − (ψ_a − ψ_b) when locked.
  return 360.0 * std::abs(analysis::wrap_half(tau(a) - tau(b) + p[a] - p[b]));
}

TEST(BodyLayer, KickedLegRecoversWithinFiveSeconds) {
  const CpgConfig config{};
  double worst_recovery_s = 0.0;
  for (Gait gait : kAllGaits) {
    const double beta = gait_pattern(gait).duty_factor;
    const auto map = TimePhaseMap<double>::make(beta);
    for (std::size_t kicked_leg = 0; kicked_leg < robot::kNumLegs; ++kicked_leg) {
      Cpg<float> cpg(config, kDt_s, gait);
      CpgInput<float> input{};
      for (auto& theta : input.theta_hk_rad) theta = static_cast<float>(aligned_theta_hk_rad(beta));
      cpg.reset_to_pattern(1.0f, input.theta_hk_rad);
      const std::size_t witness = robot::contralateral(kicked_leg);
      test::CpgRecording rec;
      const int kick_step = 2000;
      for (int n = 0; n < 12000; ++n) {
        if (n == kick_step) {
          // Displace the leg's three oscillators by 0.4 of a period, in time phase.
          for (robot::Joint j : {robot::Joint::kHip, robot::Joint::kKnee, robot::Joint::kAnkle}) {
            const std::size_t i = robot::joint_index(kicked_leg, j);
            const auto s = cpg.states()[i];
            const double angle = math::wrap_two_pi(math::atan2(static_cast<double>(s.y), static_cast<double>(s.x)));
            const double moved = map.angle_rad(math::wrap_unit(map.cycles(angle) + 0.4));
            const double r = std::hypot(s.x, s.y);
            cpg.set_state(i, {static_cast<float>(r * std::cos(moved)), static_cast<float>(r * std::sin(moved))});
          }
          ASSERT_NEAR(phase_error_deg(cpg, map, gait, kicked_leg, witness), 0.4 * 360.0, 3.0);
        }
        cpg.step(input);
        const double t = (n + 1) * kDt_s;
        rec.add(t, cpg);
      }
      // Recovered when every later cycle's lags, measured from events, are within 3°.
      const double kick_s = kick_step * kDt_s;
      const auto lock = analysis::measure_lock(rec.hips(), test::wanted_offsets(gait), kick_s, kLockToleranceDeg);
      ASSERT_GE(lock.locked_at_s, 0.0) << gait_name(gait) << " leg " << kicked_leg + 1;
      const double recovery_s = std::max(0.0, lock.locked_at_s - kick_s);
      EXPECT_LT(recovery_s, 5.0) << gait_name(gait) << " leg " << kicked_leg + 1;
      worst_recovery_s = std::max(worst_recovery_s, recovery_s);
    }
  }
  std::printf("[figure] kick of 0.4 period, every leg, every gait: worst recovery to < 3 deg %.2f s\n", worst_recovery_s);
}

}  // namespace
}  // namespace boogie::core
