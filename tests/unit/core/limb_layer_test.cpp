// The limb layer (eq. 3.10): knee and ankle lock half a period apart, and the knee follows the
// hip with the lag the policy asks for.
#include <cstdio>

#include <gtest/gtest.h>

#include "boogie/core/joint_map.hpp"
#include "cpg_harness.hpp"

namespace boogie::core {
namespace {

constexpr double kDt_s = 0.001;

struct LimbLags {
  double worst_knee_ankle_error_deg = 0.0;
  double worst_hip_knee_error_deg = 0.0;
};

LimbLags run(Gait gait, const std::array<double, robot::kNumLegs>& theta_hk_rad, std::uint64_t seed) {
  Cpg<float> cpg(CpgConfig{}, kDt_s, gait);
  test::randomise(cpg, seed, /*random_x=*/true);
  CpgInput<float> input{};
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) input.theta_hk_rad[leg] = static_cast<float>(theta_hk_rad[leg]);
  test::CpgRecording rec;
  for (int n = 0; n < 12000; ++n) {
    cpg.step(input);
    rec.add((n + 1) * kDt_s, cpg);
  }
  LimbLags out;
  const double settle_s = 6.0;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const auto& hip = rec.osc[robot::joint_index(leg, robot::Joint::kHip)].maxima_s();
    const auto& knee = rec.osc[robot::joint_index(leg, robot::Joint::kKnee)].maxima_s();
    const auto& ankle = rec.osc[robot::joint_index(leg, robot::Joint::kAnkle)].maxima_s();
    const double wanted_hk = theta_hk_rad[leg] / math::kTwoPi;
    for (const auto& s : analysis::lags(knee, ankle)) {
      if (s.at_s < settle_s) continue;
      out.worst_knee_ankle_error_deg =
          std::max(out.worst_knee_ankle_error_deg, 360.0 * std::abs(analysis::wrap_half(s.lag_cycles - 0.5)));
    }
    for (const auto& s : analysis::lags(hip, knee)) {
      if (s.at_s < settle_s) continue;
      out.worst_hip_knee_error_deg =
          std::max(out.worst_hip_knee_error_deg, 360.0 * std::abs(analysis::wrap_half(s.lag_cycles - wanted_hk)));
    }
  }
  return out;
}

TEST(LimbLayer, KneeAndAnkleLockHalfAPeriodApartAndKneeFollowsTheHipLag) {
  double worst_ka = 0.0;
  double worst_hk = 0.0;
  for (Gait gait : kAllGaits) {
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      // Each leg gets its own lag, spread over the whole circle.
      std::array<double, robot::kNumLegs> theta{};
      std::mt19937_64 rng(seed);
      for (double& t : theta) t = test::uniform(rng, 0.0, math::kTwoPi);
      const LimbLags lags = run(gait, theta, seed);
      // Measured: 0.77 deg and 0.58 deg at worst (docs/ARCHITECTURE.md, "The CPG").
      EXPECT_LT(lags.worst_knee_ankle_error_deg, 1.5) << gait_name(gait) << " seed " << seed;
      EXPECT_LT(lags.worst_hip_knee_error_deg, 1.2) << gait_name(gait) << " seed " << seed;
      worst_ka = std::max(worst_ka, lags.worst_knee_ankle_error_deg);
      worst_hk = std::max(worst_hk, lags.worst_hip_knee_error_deg);
    }
  }
  std::printf("[figure] limb layer, 3 gaits x 10 random starts and lags: knee-ankle 180 deg within %.3f deg, "
              "hip-knee lag within %.3f deg\n", worst_ka, worst_hk);
}

TEST(LimbLayer, KneeFollowsAChangeOfTheLagInput) {
  Cpg<float> cpg(CpgConfig{}, kDt_s, Gait::kTripod);
  CpgInput<float> input{};
  for (auto& t : input.theta_hk_rad) t = static_cast<float>(0.5 * math::kPi);
  cpg.reset_to_pattern(1.0f, input.theta_hk_rad);
  test::CpgRecording rec;
  for (int n = 0; n < 8000; ++n) {
    if (n == 2000) input.theta_hk_rad[2] = static_cast<float>(1.5 * math::kPi);  // leg 3 only
    cpg.step(input);
    rec.add((n + 1) * kDt_s, cpg);
  }
  const auto samples = analysis::lags(rec.osc[robot::joint_index(2, robot::Joint::kHip)].maxima_s(),
                                      rec.osc[robot::joint_index(2, robot::Joint::kKnee)].maxima_s());
  ASSERT_GT(samples.size(), 4U);
  EXPECT_NEAR(samples.front().lag_cycles, 0.25, 3.0 / 360.0);
  EXPECT_NEAR(samples.back().lag_cycles, 0.75, 3.0 / 360.0);
}

}  // namespace
}  // namespace boogie::core
