// The control tick: float and Q7.24 agree, fixed-point never wraps, bad inputs stay safe.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>

#include "boogie/core/controller.hpp"

namespace boogie::core {
namespace {

/// A scripted minute of walking: policy updates at 20 Hz (μ and lags wander), a gait change at
/// 20 s and 40 s, and joint readings that trail the targets like a sluggish servo would.
struct Scenario {
  static constexpr double kDuration_s = 60.0;
  static CpgInput<double> policy(double t_s) {
    const double t = std::floor(t_s * 20.0) / 20.0;  // held for 50 ms
    CpgInput<double> in{};
    in.mu = 0.9 + 0.2 * std::sin(0.3 * t);
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      in.theta_hk_rad[leg] = aligned_theta_hk_rad(0.5) + 0.3 * std::sin(0.2 * t + static_cast<double>(leg));
    }
    return in;
  }
  static Gait gait(double t_s) { return t_s < 20.0 ? Gait::kTripod : (t_s < 40.0 ? Gait::kWave : Gait::kRipple); }
};

template <class T>
CpgInput<T> convert(const CpgInput<double>& in) {
  CpgInput<T> out{from_double<T>(in.mu), {}};
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) out.theta_hk_rad[leg] = from_double<T>(in.theta_hk_rad[leg]);
  return out;
}

TEST(Controller, FixedPointTracksFloatWithinAMilliradianOverSixtySeconds) {
  const ControllerConfig config{};
  FixedEvents::reset();  // before construction: set-up conversions must not saturate either
  Controller<float> cf(config, Gait::kTripod);
  Controller<Q7_24> cq(config, Gait::kTripod);
  Controller<double> cd(config, Gait::kTripod);
  JointSensors<double> sensors{};
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) sensors.q_rad[i] = cd.output().q_ref_rad[i];

  double worst_fixed_float = 0.0;
  double worst_fixed_double = 0.0;
  double worst_float_double = 0.0;
  double worst_tau = 0.0;
  double worst_tau_elsewhere = 0.0;  // but at a target's range-clamp edge
  int tau_edges = 0;
  const double dt = 1.0 / config.rate_hz;
  const int ticks = static_cast<int>(Scenario::kDuration_s * config.rate_hz);
  Gait gait = Gait::kTripod;
  for (int n = 0; n < ticks; ++n) {
    const double t = n * dt;
    if (Scenario::gait(t) != gait) {
      gait = Scenario::gait(t);
      cf.set_gait(gait);
      cq.set_gait(gait);
      cd.set_gait(gait);
    }
    const auto in = Scenario::policy(t);
    JointSensors<float> sf;
    JointSensors<Q7_24> sq;
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      sf.q_rad[i] = static_cast<float>(sensors.q_rad[i]);
      sf.qd_rad_s[i] = static_cast<float>(sensors.qd_rad_s[i]);
      sq.q_rad[i] = from_double<Q7_24>(sensors.q_rad[i]);
      sq.qd_rad_s[i] = from_double<Q7_24>(sensors.qd_rad_s[i]);
    }
    const auto& of = cf.tick(sf, convert<float>(in));
    const auto& oq = cq.tick(sq, convert<Q7_24>(in));
    const auto& od = cd.tick(sensors, in);
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      const double qf = of.q_ref_rad[i];
      const double qq = oq.q_ref_rad[i].to_double();
      worst_fixed_float = std::max(worst_fixed_float, std::abs(qq - qf));
      worst_fixed_double = std::max(worst_fixed_double, std::abs(qq - od.q_ref_rad[i]));
      worst_float_double = std::max(worst_float_double, std::abs(qf - od.q_ref_rad[i]));
      const double dtau = std::abs(oq.tau_Nm[i].to_double() - of.tau_Nm[i]);
      worst_tau = std::max(worst_tau, dtau);
      if (dtau > 0.01) {
        ++tau_edges;
      } else {
        worst_tau_elsewhere = std::max(worst_tau_elsewhere, dtau);
      }
      // The "servo": first-order lag of 20 ms behind the double controller's target.
      const double qd = (od.q_ref_rad[i] - sensors.q_rad[i]) / 0.02;
      sensors.q_rad[i] += qd * dt;
      sensors.qd_rad_s[i] = qd;
    }
  }
  EXPECT_LT(worst_fixed_float, 1e-3);
  // Measured 4.1e-5 and 3.9e-5 rad against double.
  EXPECT_LT(worst_fixed_double, 1e-4);
  EXPECT_LT(worst_float_double, 1e-4);
  EXPECT_EQ(FixedEvents::saturations(), 0U) << "saturation in normal operation";
  // The torques agree within 3 mN m (measured 0.0029), except on the tick a knee target leaves
  // its range clamp (0 deg): one number type leaves it a tick before the other, and q̇_ref jumps
  // from 0 to the target's speed there (Kd · 4.2 rad/s: up to the 10 N m limit). Measured: 2 such
  // samples of the 1,080,000.
  EXPECT_LT(worst_tau_elsewhere, 0.005);
  EXPECT_LE(tau_edges, 2);
  std::printf("[figure] 60 s scripted run (gait changes, 20 Hz policy): max |q_ref fixed - float| %.3g rad, "
              "fixed - double %.3g rad, float - double %.3g rad, max |tau fixed - float| %.3g N m (%d samples at a "
              "range-clamp edge; elsewhere %.3g N m), fixed saturations %u\n",
              worst_fixed_float, worst_fixed_double, worst_float_double, worst_tau, tau_edges, worst_tau_elsewhere,
              FixedEvents::saturations());
}

TEST(Controller, ExtremeFixedInputsSaturateAndNeverWrap) {
  Controller<Q7_24> c(ControllerConfig{}, Gait::kTripod);
  FixedEvents::reset();
  JointSensors<Q7_24> s;
  // Readings far below every target with huge negative velocity: every joint must push hard +.
  for (auto& q : s.q_rad) q = Q7_24::lowest();
  for (auto& qd : s.qd_rad_s) qd = Q7_24::lowest();
  const auto& out = c.tick(s, CpgInput<Q7_24>{});
  for (const Q7_24 tau : out.tau_Nm) EXPECT_EQ(tau, from_double<Q7_24>(robot::kServoTorqueLimit_Nm));
  EXPECT_GT(FixedEvents::saturations(), 0U);
  for (auto& q : s.q_rad) q = Q7_24::max();
  for (auto& qd : s.qd_rad_s) qd = Q7_24::max();
  const auto& out2 = c.tick(s, CpgInput<Q7_24>{});
  for (const Q7_24 tau : out2.tau_Nm) EXPECT_EQ(tau, from_double<Q7_24>(-robot::kServoTorqueLimit_Nm));
}

TEST(Controller, NonFiniteReadingsGiveZeroTorqueOnThatJointOnly) {
  Controller<float> c(ControllerConfig{}, Gait::kTripod);
  JointSensors<float> s{};
  s.q_rad[4] = std::numeric_limits<float>::quiet_NaN();
  s.qd_rad_s[7] = std::numeric_limits<float>::infinity();
  const auto& out = c.tick(s, CpgInput<float>{});
  EXPECT_EQ(out.tau_Nm[4], 0.0f);
  EXPECT_EQ(out.tau_Nm[7], 0.0f);
  EXPECT_EQ(c.counters().non_finite_sensor, 2U);
  // The other joints get what a controller with only finite readings commands, to the bit.
  Controller<float> clean(ControllerConfig{}, Gait::kTripod);
  JointSensors<float> finite = s;
  finite.q_rad[4] = 0.0f;
  finite.qd_rad_s[7] = 0.0f;
  const auto& expected = clean.tick(finite, CpgInput<float>{});
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
    if (i == 4 || i == 7) continue;
    EXPECT_EQ(out.tau_Nm[i], expected.tau_Nm[i]) << "joint " << i;
  }
}

TEST(Controller, RejectsNonFiniteCpgInputsAndClampsTheAmplitude) {
  Controller<float> c(ControllerConfig{}, Gait::kTripod);
  CpgInput<float> in{};
  in.mu = std::numeric_limits<float>::quiet_NaN();
  in.theta_hk_rad[0] = std::numeric_limits<float>::infinity();
  c.tick(JointSensors<float>{}, in);
  EXPECT_EQ(c.counters().rejected_input, 2U);
  // μ far above mu_max: the oscillators settle at mu_max, not beyond.
  in = CpgInput<float>{};
  in.mu = 1e6f;
  for (int n = 0; n < 3000; ++n) c.tick(JointSensors<float>{}, in);
  // (A μ ignored or rejected would leave them at 1: the amplitude must reach mu_max.)
  for (const auto& s : c.cpg().states()) EXPECT_NEAR(std::hypot(s.x, s.y), ControllerConfig{}.mu_max, 0.01 * ControllerConfig{}.mu_max);
}

TEST(Controller, SetUpOfEveryPresetFitsTheFixedFormats) {
  for (const ControllerConfig& config :
       {ControllerConfig{}, ControllerConfig::thesis(), for_gravity(ControllerConfig{}, robot::kMarsGravity_mps2),
        for_gravity(ControllerConfig{}, robot::kMoonGravity_mps2)}) {
    for (Gait gait : kAllGaits) {
      FixedEvents::reset();
      Controller<Q7_24> c(config, gait);
      for (int n = 0; n < 2000; ++n) c.tick(JointSensors<Q7_24>{}, CpgInput<Q7_24>{});
      EXPECT_EQ(FixedEvents::saturations(), 0U) << gait_name(gait);
    }
  }
}

TEST(Controller, RateIsConfigurable) {
  ControllerConfig config{};
  config.rate_hz = 500.0;
  ASSERT_EQ(validate(config), ConfigError::kOk);
  Controller<float> c(config, Gait::kTripod);
  EXPECT_FLOAT_EQ(c.dt_s(), 0.002f);
  // One tripod period (2π/ω_sw) at 500 Hz: the hip returns to where it started.
  const int period_ticks = static_cast<int>(std::lround(2.0 * robot::kPi / config.cpg.omega_swing_rad_s * 500.0));
  const float x0 = c.cpg().states()[0].x;
  const CpgInput<float> in{};
  for (int n = 0; n < period_ticks; ++n) c.tick(JointSensors<float>{}, in);
  EXPECT_NEAR(c.cpg().states()[0].x, x0, 0.02f);
}

// The CPG spread over ticks is the CPG stepped whole at its own rate: after every block of
// cpg_ticks_per_step ticks the controller's CPG holds, bit for bit, what a Cpg at dt = 4 ms gives
// from the same start (gait transitions and input changes included), and the targets move
// by a bounded step every tick, also across the blocks.
TEST(Controller, TheCpgSpreadOverTicksIsTheCpgSteppedWholeAtItsRate) {
  ControllerConfig config{};
  ASSERT_EQ(config.cpg_ticks_per_step, 4U);
  Controller<float> c(config, Gait::kTripod);
  Cpg<float> whole(config.cpg, 4.0 / config.rate_hz, Gait::kTripod);
  const CpgInput<float> start = convert<float>(Scenario::policy(0.0));
  c.reset(start);
  whole.reset_to_pattern(start.mu, start.theta_hk_rad);
  double worst_step_rad = 0.0;
  CpgInput<float> block_input = start;
  for (int n = 0; n < 20000; ++n) {
    const double t = n / config.rate_hz;
    if (n == 8000) c.set_gait(Gait::kWave);  // the step under way (begun at 7999) is the old gait's
    const CpgInput<float> in = convert<float>(Scenario::policy(t));
    const auto before = c.output().q_ref_rad;
    const auto& out = c.tick(JointSensors<float>{}, in);
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      worst_step_rad = std::max(worst_step_rad, static_cast<double>(std::abs(out.q_ref_rad[i] - before[i])));
    }
    // A step begins on a block's last tick with the input of that tick, and is whole three ticks on.
    if (n % 4 == 2) {
      whole.step(block_input);
      if (n == 8002) whole.set_gait(Gait::kWave);
      for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
        ASSERT_EQ(c.cpg().states()[i].x, whole.states()[i].x) << "tick " << n << " oscillator " << i;
        ASSERT_EQ(c.cpg().states()[i].y, whole.states()[i].y) << "tick " << n << " oscillator " << i;
      }
    }
    if (n % 4 == 3) block_input = in;
  }
  EXPECT_LT(worst_step_rad, c.max_target_step_rad());  // never the slew limit: the targets glide
}

// Outside the switch's window the CPG uses its cached steady steps: the numbers are the ones the
// full switch gives (uncoupled oscillators, every phase, the tripod's and the wave's β).
TEST(Cpg, TheSteadySwitchGivesTheFullSwitchsNumbers) {
  for (Gait gait : {Gait::kTripod, Gait::kWave}) {
    CpgConfig config{};
    config.body_coupling_per_s = 0.0;
    config.limb_coupling_per_s = 0.0;
    const double dt = 0.004;
    Cpg<float> cpg(config, dt, gait);
    const float beta = static_cast<float>(gait_pattern(gait).duty_factor);
    const float swing = static_cast<float>(config.omega_swing_rad_s * dt);
    const float stance = (1.0f - beta) / beta * swing;
    const float sqrt_a = static_cast<float>(std::sqrt(config.switch_sharpness));
    const float saturation = static_cast<float>(15.9 / config.switch_sharpness);
    const float alpha_dt = static_cast<float>(config.alpha_per_s * dt);
    for (int k = 0; k < 3600; ++k) {
      const float phase = static_cast<float>(k) * 0.1f * static_cast<float>(robot::kDegToRad);
      const std::size_t i = static_cast<std::size_t>(k) % Cpg<float>::kNumOscillators;
      const HopfState<float> s{0.9f * std::cos(phase), 0.9f * std::sin(phase)};
      cpg.set_state(i, s);
      cpg.step(CpgInput<float>{});
      const float r = std::sqrt(s.x * s.x + s.y * s.y);
      const HopfState<float> expected =
          hopf_step(s, switched_step_rad(s.y / std::max(r, 1e-3f), sqrt_a, saturation, stance, swing), 1.0f, alpha_dt, HopfState<float>{});
      ASSERT_EQ(cpg.states()[i].x, expected.x) << gait_name(gait) << " phase " << phase;
      ASSERT_EQ(cpg.states()[i].y, expected.y) << gait_name(gait) << " phase " << phase;
    }
  }
}

TEST(Controller, ValidateNamesTheBadField) {
  ControllerConfig c{};
  c.rate_hz = 0.0;
  EXPECT_EQ(validate(c), ConfigError::kRate);
  c = ControllerConfig{};
  c.cpg.alpha_per_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validate(c), ConfigError::kAlpha);
  c = ControllerConfig{};
  c.mu_max = 5.0;
  EXPECT_EQ(validate(c), ConfigError::kMuMax);
  c = ControllerConfig{};
  c.cpg_ticks_per_step = 0;
  EXPECT_EQ(validate(c), ConfigError::kCpgTicksPerStep);
  c.cpg_ticks_per_step = 11;
  EXPECT_EQ(validate(c), ConfigError::kCpgTicksPerStep);
  c.cpg_ticks_per_step = 10;
  c.cpg.omega_swing_rad_s = 30.0;  // 0.3 rad a CPG step: too coarse for the switch
  EXPECT_EQ(validate(c), ConfigError::kOmega);
  c = ControllerConfig{};
  c.step.tripod_hip_amplitude_rad = 0.0;
  EXPECT_EQ(validate(c), ConfigError::kStep);
  c.step.tripod_hip_amplitude_rad = 0.8;  // past the 45° hip range
  EXPECT_EQ(validate(c), ConfigError::kStep);
  EXPECT_EQ(validate(ControllerConfig{}), ConfigError::kOk);
  EXPECT_EQ(validate(ControllerConfig::thesis()), ConfigError::kOk);
}

/// The default map's joint targets over `ticks` ticks of `gait` from its pattern (no sensors).
template <class F>
void for_each_target(Gait gait, int ticks, F&& f) {
  Controller<double> c(ControllerConfig{}, gait);
  for (int n = 0; n < ticks; ++n) f(c.tick(JointSensors<double>{}, CpgInput<double>{}));
}

TEST(JointMap, DefaultKneeIsSetDownNotDrivenDown) {
  // Two tripod periods: the knee's velocity target is never negative (it follows the oscillator up
  // and is left to the PD on the way down), while its position target does come down; the hip's
  // velocity target takes both signs.
  int knee_lifting = 0;
  int knee_falling = 0;
  int hip_back = 0;
  double previous_knee = 0.0;
  for_each_target(Gait::kTripod, 2000, [&](const TickOutput<double>& out) {
    const std::size_t knee = robot::joint_index(0, robot::Joint::kKnee);
    EXPECT_GE(out.qd_ref_rad_s[knee], 0.0);
    knee_lifting += out.qd_ref_rad_s[knee] > 0.0 ? 1 : 0;
    knee_falling += out.q_ref_rad[knee] < previous_knee ? 1 : 0;
    previous_knee = out.q_ref_rad[knee];
    hip_back += out.qd_ref_rad_s[robot::joint_index(0, robot::Joint::kHip)] < 0.0 ? 1 : 0;
  });
  EXPECT_GT(knee_lifting, 150);
  EXPECT_GT(knee_falling, 150);
  EXPECT_GT(hip_back, 600);
  // The thesis' identity map feeds every velocity through, down as well.
  Controller<double> thesis(ControllerConfig::thesis(), Gait::kTripod);
  double lowest = 0.0;
  for (int n = 0; n < 2000; ++n) {
    const auto& out = thesis.tick(JointSensors<double>{}, CpgInput<double>{});
    lowest = std::min(lowest, out.qd_ref_rad_s[robot::joint_index(0, robot::Joint::kKnee)]);
  }
  EXPECT_LT(lowest, -0.1);
}

TEST(JointMap, TheTripodTakesTheShorterStride) {
  const StepShape step{};
  EXPECT_DOUBLE_EQ(hip_amplitude_for(0.5, step.tripod_hip_amplitude_rad, step.hip_amplitude_rad), step.tripod_hip_amplitude_rad);
  EXPECT_DOUBLE_EQ(hip_amplitude_for(0.75, step.tripod_hip_amplitude_rad, step.hip_amplitude_rad), step.hip_amplitude_rad);
  EXPECT_DOUBLE_EQ(hip_amplitude_for(5.0 / 6.0, step.tripod_hip_amplitude_rad, step.hip_amplitude_rad), step.hip_amplitude_rad);
  EXPECT_NEAR(hip_amplitude_for(0.625, step.tripod_hip_amplitude_rad, step.hip_amplitude_rad),
              0.5 * (step.tripod_hip_amplitude_rad + step.hip_amplitude_rad), 1e-12);
  // On the running controller: leg 1's hip swings ±amplitude (μ = 1 puts the oscillator on x = ±1).
  for (Gait gait : kAllGaits) {
    double widest = 0.0;
    for_each_target(gait, 3000, [&](const TickOutput<double>& out) {
      widest = std::max(widest, std::abs(out.q_ref_rad[robot::joint_index(0, robot::Joint::kHip)]));
    });
    const double expected = gait == Gait::kTripod ? step.tripod_hip_amplitude_rad : step.hip_amplitude_rad;
    EXPECT_NEAR(widest, expected, 0.01 * expected) << gait_name(gait);
  }
}

TEST(ControllerConfig, ForGravityScalesEveryRateByTheFroudeFactor) {
  const ControllerConfig earth{};
  const ControllerConfig same = for_gravity(earth, robot::kEarthGravity_mps2);
  EXPECT_DOUBLE_EQ(same.cpg.omega_swing_rad_s, earth.cpg.omega_swing_rad_s);
  EXPECT_DOUBLE_EQ(same.pd[1].kp_Nm_per_rad, earth.pd[1].kp_Nm_per_rad);
  const ControllerConfig moon = for_gravity(earth, robot::kMoonGravity_mps2);
  const double s = std::sqrt(robot::kMoonGravity_mps2 / robot::kEarthGravity_mps2);
  EXPECT_NEAR(moon.cpg.omega_swing_rad_s, earth.cpg.omega_swing_rad_s * s, 1e-12);
  EXPECT_NEAR(moon.cpg.alpha_per_s, earth.cpg.alpha_per_s * s, 1e-9);
  EXPECT_NEAR(moon.cpg.body_coupling_per_s, earth.cpg.body_coupling_per_s * s, 1e-12);
  EXPECT_NEAR(moon.cpg.gait_transition_s, earth.cpg.gait_transition_s / s, 1e-12);
  EXPECT_NEAR(moon.max_target_rate_rad_s, earth.max_target_rate_rad_s * s, 1e-12);
  for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) {
    EXPECT_NEAR(moon.pd[j].kp_Nm_per_rad, earth.pd[j].kp_Nm_per_rad * s * s, 1e-12);
    EXPECT_NEAR(moon.pd[j].kd_Nms_per_rad, earth.pd[j].kd_Nms_per_rad * s, 1e-12);
  }
  EXPECT_EQ(validate(moon), ConfigError::kOk);
  EXPECT_EQ(validate(for_gravity(earth, robot::kMarsGravity_mps2)), ConfigError::kOk);
}

}  // namespace
}  // namespace boogie::core
