// The RL environment: sizes and ranges of observation and action, the thesis' action mapping,
// eq. 4.1, isdone, reproducibility and randomisation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "boogie/env/env.hpp"

namespace boogie::env {
namespace {

struct Episode {
  double thesis_reward = 0.0;
  double reward = 0.0;
  int steps = 0;
  bool terminal = false;
  std::vector<double> first_obs;
  walk::WalkSummary summary;
};

Episode run(Env& env, std::uint64_t seed, const std::vector<double>& action) {
  Episode e;
  e.first_obs = env.reset(seed);
  for (;;) {
    const StepResult r = env.step(action);
    e.thesis_reward += r.thesis_reward;
    e.reward += r.reward;
    ++e.steps;
    for (double o : env.observation()) EXPECT_TRUE(o >= -1.0 && o <= 1.0) << o;
    if (r.done) {
      e.terminal = r.terminal;
      break;
    }
  }
  e.summary = env.finish().summary;
  return e;
}

TEST(Env, SizesFollowTheThesis) {
  EXPECT_EQ(observation_size(Observation::kThesis, ActionSpace::kFull), 72U + 7U);
  EXPECT_EQ(observation_size(Observation::kThesis, ActionSpace::kTripod), 72U + 3U);
  Env env(EnvConfig::thesis());
  EXPECT_EQ(env.action_size(), 3U);
  EXPECT_EQ(env.reset(1).size(), 75U);
  // The default observes what the firmware receives: no trunk position or velocity.
  EXPECT_EQ(observation_size(Observation::kFirmware, ActionSpace::kTripod), 66U + 3U);
  // ... and the host's command (issue 21): vx and ωz before the previous action.
  EXPECT_EQ(observation_size(Observation::kFirmware, ActionSpace::kTripodCommand), 66U + 2U + 3U);
  Env fw(EnvConfig::project_default());
  EXPECT_EQ(fw.reset(1).size(), 71U);
}

// The firmware's observation (its layout; that its values are the node's is
// Walk.TheFirmwareViewIsWhatTheNodeDecodes).
TEST(Env, TheFirmwareObservationEndsWithTheCommandAndThePreviousAction) {
  Env env(EnvConfig::project_default());
  env.reset(3);
  for (int k = 0; k < 3; ++k) env.step(std::vector<double>{0.2, -0.1, 0.3});
  const std::vector<double> obs = env.observation();
  ASSERT_EQ(obs.size(), 71U);
  for (std::size_t i = 0; i < 68; ++i) {
    EXPECT_GE(obs[i], -1.0);
    EXPECT_LE(obs[i], 1.0);
  }
  // The command in force, by its scales: the host's, rate-limited from 0 at 1 m/s² and 3 rad/s²
  // (0.15 s after the start it has come 0.15 m/s and 0.45 rad/s of the way).
  const auto c = env.command_at(0.0);
  ASSERT_TRUE(c);
  const double vx = std::clamp(c->vx_mps, -0.15, 0.15) / core::ObservationScale::kCommandSpeed_mps;
  const double wz = std::clamp(c->wz_rad_s, -0.45, 0.45) / core::ObservationScale::kCommandYawRate_rad_s;
  EXPECT_NEAR(obs[66], vx, 0.01) << c->vx_mps;
  EXPECT_NEAR(obs[67], wz, 0.01) << c->wz_rad_s;
  EXPECT_EQ(obs[68], 0.2);  // the previous action, as given
  EXPECT_EQ(obs[70], 0.3);
}

// Training's commands: drawn from the episode's seed over the issue's range, the shares as
// configured, a second command in half the episodes; the same seed, the same commands.
TEST(Env, TrainingEpisodesHoldTheCommandsTheirSeedsDraw) {
  EnvConfig c = EnvConfig::project_default();
  c.steps = 1;
  Env env(c);
  int straight = 0, spot = 0, still = 0, changed = 0;
  double vx_lo = 1, vx_hi = -1, wz_hi = 0;
  const int n = 400;
  for (int seed = 0; seed < n; ++seed) {
    env.reset(static_cast<std::uint64_t>(seed));
    const auto a = env.command_at(0.0);
    const auto b = env.command_at(9.99);
    ASSERT_TRUE(a && b);
    changed += a->vx_mps != b->vx_mps || a->wz_rad_s != b->wz_rad_s ? 1 : 0;
    vx_lo = std::min(vx_lo, a->vx_mps);
    vx_hi = std::max(vx_hi, a->vx_mps);
    wz_hi = std::max(wz_hi, std::abs(a->wz_rad_s));
    still += a->vx_mps == 0.0 && a->wz_rad_s == 0.0 ? 1 : 0;
    spot += a->vx_mps == 0.0 && a->wz_rad_s != 0.0 ? 1 : 0;
    straight += a->vx_mps != 0.0 && a->wz_rad_s == 0.0 ? 1 : 0;
    env.finish();
  }
  EXPECT_LT(vx_lo, -0.09);
  EXPECT_GE(vx_lo, -0.1);
  EXPECT_GT(vx_hi, 0.34);
  EXPECT_LE(vx_hi, 0.35);
  EXPECT_GT(wz_hi, 0.59);
  EXPECT_LE(wz_hi, 0.6);
  EXPECT_NEAR(straight, 0.3 * n, 0.06 * n);
  EXPECT_NEAR(spot, 0.1 * n, 0.04 * n);
  EXPECT_NEAR(still, 0.05 * n, 0.03 * n);
  EXPECT_NEAR(changed, 0.5 * n, 0.08 * n);
  env.reset(17);
  const auto first = env.command_at(0.0);
  env.finish();
  env.reset(17);
  EXPECT_EQ(env.command_at(0.0)->vx_mps, first->vx_mps);
  env.finish();
}

// The tracking reward: standing still under a moving command earns nothing, tracking it earns
// what eq. 4.1 pays for that speed, and overshooting costs as much as undershooting.
TEST(Env, TheTrackingRewardDoesNotPayForStandingStill) {
  const CommandReward w;
  EXPECT_DOUBLE_EQ(tracking_reward(w, 0.3, 0.0, 0.0, 0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(tracking_reward(w, 0.3, 0.0, 0.3, 0.0, 0.0), w.vx * 0.3);
  EXPECT_DOUBLE_EQ(tracking_reward(w, 0.3, 0.0, 0.4, 0.0, 0.0), tracking_reward(w, 0.3, 0.0, 0.2, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(tracking_reward(w, 0.0, 0.5, 0.0, 0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(tracking_reward(w, 0.0, 0.5, 0.0, 0.0, 0.5), w.wz * 0.5);
  EXPECT_LT(tracking_reward(w, 0.0, 0.0, 0.1, 0.0, 0.0), 0.0);  // moving under a stand command costs
  EXPECT_LT(tracking_reward(w, 0.3, 0.0, 0.3, 0.05, 0.0), w.vx * 0.3);  // so does sliding sideways
}

// The tracking term reads the speed over the last gait cycle (20 steps of the 1 s tripod), not a
// step's: the bare CPG walking exactly its command (0.2114 m/s, stride 1) earns nearly the whole
// of it every step once a cycle has passed, though its speed in a 50 ms step sways by ±50 %.
TEST(Env, TheTrackingTermReadsTheSpeedOverAGaitCycle) {
  EnvConfig c = EnvConfig::project_default();
  c.action_space = ActionSpace::kTripod;  // the a = 0 gait, no policy observing
  c.commands.on = false;
  c.shaping = {};
  c.randomisation = {};
  c.steps = 100;
  auto plan = std::make_shared<host::HostPlan>();
  const double v = c.walk.control.motion.speed_per_stride_mps;
  plan->script.push_back({0.0, {host::Action::kWalk, core::Gait::kTripod, v, 0.0}});
  c.walk.host = plan;
  Env env(c);
  env.reset(1);
  const std::vector<double> zero(env.action_size(), 0.0);
  double worst = 1e9;
  double best = -1e9;
  for (int step = 0; step < c.steps; ++step) {
    const StepResult r = env.step(zero);
    const double tracking = r.reward - r.terms.alive - r.terms.height - r.terms.pitch;
    if (step >= 40) {
      worst = std::min(worst, tracking);
      best = std::max(best, tracking);
    }
  }
  env.finish();
  std::printf("[figure] tracking term at %.4f m/s, steps 40..99: %.4f .. %.4f (most %.4f)\n", v, worst, best, c.command_reward.vx * v);
  EXPECT_LE(best, c.command_reward.vx * v + 1e-12);
  EXPECT_GE(worst, c.command_reward.vx * (v - 0.01));  // within 1 cm/s of the command in every window
}

TEST(Env, TheThesisActionMapping) {
  EnvConfig c = EnvConfig::thesis();
  c.action_space = ActionSpace::kFull;
  Env env(c);
  const std::vector<double> lo{-1, -1, -0.5, 0, 0.5, 1, 1};
  const core::CpgInput<double> in = env.to_cpg_input(lo);
  EXPECT_DOUBLE_EQ(in.mu, 0.0);  // (a + 1)/2 · μ_max
  EXPECT_DOUBLE_EQ(env.to_cpg_input(std::vector<double>{1, 0, 0, 0, 0, 0, 0}).mu, robot::kPi);
  EXPECT_DOUBLE_EQ(in.theta_hk_rad[0], -2.0 * robot::kPi / 3.0);  // a · θ_max
  EXPECT_DOUBLE_EQ(in.theta_hk_rad[2], 0.0);
  EXPECT_DOUBLE_EQ(in.theta_hk_rad[5], 2.0 * robot::kPi / 3.0);
  // The tripod action: (μ, θ_even, θ_odd), legs numbered from 1.
  Env tripod(EnvConfig::thesis());
  const core::CpgInput<double> t = tripod.to_cpg_input(std::vector<double>{0, 0.5, -0.5});
  EXPECT_DOUBLE_EQ(t.mu, 0.5 * robot::kPi);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    EXPECT_DOUBLE_EQ(t.theta_hk_rad[leg], (leg % 2 == 1 ? 0.5 : -0.5) * 2.0 * robot::kPi / 3.0) << leg;
  }
}

// The default preset's zero action is the tuned CPG: it walks a regular tripod, and eq. 4.1 over
// the 200 steps is what the walk's speed predicts (2 · Σ v_x · ... ≈ 400 · mean v_x + 0.6).
TEST(Env, TheDefaultPresetsZeroActionIsTheTunedGait) {
  EnvConfig c = EnvConfig::project_default();
  auto plan = std::make_shared<host::HostPlan>();  // the host holds the tuned tripod's speed
  plan->script.push_back({0.0, {host::Action::kWalk, core::Gait::kTripod, core::kTunedTripodSpeed_mps, 0.0}});
  c.walk.host = plan;
  Env env(c);
  const Episode e = run(env, 7, {0.0, 0.0, 0.0});
  EXPECT_EQ(e.steps, 200);
  EXPECT_FALSE(e.terminal);
  EXPECT_FALSE(e.summary.fell);
  const double predicted = 2.0 * e.summary.mean_forward_velocity_mps * 10.0 / 0.05 + 0.6;
  EXPECT_NEAR(e.thesis_reward, predicted, 0.05 * predicted);
  EXPECT_NEAR(e.summary.mean_forward_velocity_mps, 0.222, 0.01);  // measured 0.222 m/s
  std::printf("[figure] default preset, zero action (the tuned tripod): eq. 4.1 reward %.2f over 200 steps, %.3f m/s, "
              "training reward %.2f\n",
              e.thesis_reward, e.summary.mean_forward_velocity_mps, e.reward);
  // The thesis preset's zero action: μ = π/2, θ = 0.
  Env thesis(EnvConfig::thesis());
  const Episode t = run(thesis, 7, {0.0, 0.0, 0.0});
  // It falls at once (docs/ARCHITECTURE.md, "Learning"): measured, a non-foot contact at step 13.
  EXPECT_TRUE(t.terminal);
  EXPECT_EQ(t.summary.done_reason.value_or(""), "leg_contact");
  EXPECT_LE(t.steps, 20);
  std::printf("[figure] thesis preset, zero action (mu = pi/2, theta = 0): eq. 4.1 reward %.2f in %d steps%s\n", t.thesis_reward, t.steps,
              t.terminal ? (" (isdone: " + t.summary.done_reason.value_or("?") + ")").c_str() : "");
}

TEST(Env, IsdoneEndsTheEpisodeAsTerminal) {
  EnvConfig c = EnvConfig::project_default();
  c.commands.on = false;  // no host: the lateral criterion holds
  c.walk.done.max_lateral_m = 1e-4;  // any sway ends it
  Env env(c);
  const Episode e = run(env, 1, {0.0, 0.0, 0.0});
  EXPECT_LT(e.steps, 200);
  EXPECT_TRUE(e.terminal);
  EXPECT_EQ(e.summary.done_reason.value_or(""), "lateral");
}

TEST(Env, TheSameSeedGivesTheSameEpisodeAndRandomisationChangesIt) {
  EnvConfig c = EnvConfig::project_default();
  c.steps = 40;
  c.randomisation.mass_fraction = 0.2;
  c.randomisation.friction_fraction = 0.2;
  c.randomisation.sensor_noise = true;
  Env env(c);
  const std::vector<double> a{0.3, -0.2, 0.1};
  const Episode first = run(env, 11, a);
  const Episode again = run(env, 11, a);
  const Episode other = run(env, 12, a);
  EXPECT_EQ(first.thesis_reward, again.thesis_reward);
  EXPECT_EQ(first.first_obs, again.first_obs);
  EXPECT_NE(first.thesis_reward, other.thesis_reward);
}

// Sim-to-real (issue 22): every episode draws its servos, latency, load, grip, IMU bias and push
// within the ranges, from its seed and from a stream of its own (the commands and the preset's
// randomisation draw as before), and the spec a checkpoint keeps reads back exactly.
TEST(Env, SimToRealDrawsEveryEpisodesWorldWithinItsRangesAndItsSpecReadsBack) {
  EnvConfig plain = EnvConfig::project_default();
  plain.steps = 2;
  EnvConfig real = plain;
  real.sim_to_real = SimToReal::issue22();
  Env a(plain);
  Env b(real);
  double latency_lo = 1.0, latency_hi = 0.0, payload_hi = 0.0, friction_lo = 9.0, friction_hi = 0.0, push_hi = 0.0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    a.reset(seed);
    b.reset(seed);
    const walk::WalkSpec& p = a.episode_spec();
    const walk::WalkSpec& r = b.episode_spec();
    ASSERT_TRUE(p.host && r.host);
    EXPECT_EQ(p.host->script.front().command.vx_mps, r.host->script.front().command.vx_mps) << seed;  // the same commands
    EXPECT_EQ(p.plant.mass_scale, r.plant.mass_scale) << seed;
    EXPECT_EQ(p.plant.servo.latency_s, 0.0);
    EXPECT_GE(r.plant.servo.no_load_speed_rad_s, 2.93);
    EXPECT_LE(r.plant.servo.no_load_speed_rad_s, 3.87);
    EXPECT_NEAR(r.plant.servo.strength, 1.0, 0.15);
    EXPECT_LE(r.plant.servo.deadband_Nm, 0.05);
    latency_lo = std::min(latency_lo, r.plant.servo.latency_s);
    latency_hi = std::max(latency_hi, r.plant.servo.latency_s);
    payload_hi = std::max(payload_hi, r.plant.payload_fraction);
    EXPECT_LE(r.plant.payload_fraction, 0.5);
    friction_lo = std::min(friction_lo, r.plant.contact.friction);
    friction_hi = std::max(friction_hi, r.plant.contact.friction);
    EXPECT_LE(std::abs(r.sensors.attitude_rad.bias - p.sensors.attitude_rad.bias), 1.0 * robot::kDegToRad + 1e-12);
    ASSERT_EQ(r.plant.pushes.size(), 1U);
    const double push = std::hypot(r.plant.pushes[0].force_x_N, r.plant.pushes[0].force_y_N);
    EXPECT_LE(push, 10.0);
    push_hi = std::max(push_hi, push);
    EXPECT_GE(r.plant.pushes[0].t_s, 2.0);
    EXPECT_LE(r.plant.pushes[0].t_s, 8.0);
  }
  // Spread over the ranges, not stuck at one end (40 draws of U: within 15 % of each end).
  EXPECT_LT(latency_lo, 0.0015);
  EXPECT_GT(latency_hi, 0.0085);
  EXPECT_GT(payload_hi, 0.42);
  EXPECT_LT(friction_lo, 0.52);
  EXPECT_GT(friction_hi, 1.08);
  EXPECT_GT(push_hi, 8.5);
  b.reset(7);
  const double first = b.episode_spec().plant.servo.latency_s;
  b.reset(7);
  EXPECT_EQ(b.episode_spec().plant.servo.latency_s, first);  // the seed's own
  for (const SimToReal& r : {SimToReal{}, SimToReal::issue22()}) EXPECT_EQ(parse_sim_to_real(sim_to_real_spec(r)), r);
  EXPECT_EQ(sim_to_real_spec(SimToReal{}), "none");
  EXPECT_THROW(parse_sim_to_real("servo=xm540,latency_s=0.5"), std::invalid_argument);
  EXPECT_THROW(parse_sim_to_real("warp=1"), std::invalid_argument);
  EXPECT_THROW(parse_sim_to_real("friction_min=1.5,friction_max=1"), std::invalid_argument);
}

// The terrain curriculum's levels: flat at 0, every kind at the top at its hardest, the seed's
// own; the rule moves one level at a time, up on 80 % of the way, down under 50 % or on a fall.
TEST(Env, TheCurriculumsLevelsGrowToTheirHardestGroundAndMoveOneAtATime) {
  const TerrainCurriculum c{true};
  EXPECT_EQ(curriculum_terrain(c, 0, 5).kind, plant::TerrainKind::kFlat);
  int kinds[5] = {};
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const plant::TerrainConfig top = curriculum_terrain(c, c.levels + 3, seed);  // clamped
    EXPECT_EQ(top.seed, seed);
    const bool slope = top.kind == plant::TerrainKind::kSlope;
    ASSERT_NE(top.kind, plant::TerrainKind::kFlat) << "flat at the top level";
    ++kinds[top.kind == plant::TerrainKind::kRough ? 0 : top.kind == plant::TerrainKind::kSteps ? 1 : top.kind == plant::TerrainKind::kMixed ? 2 : top.slope_rad > 0 ? 3 : 4];
    if (slope) {
      EXPECT_NEAR(std::abs(top.slope_rad), 25.0 * robot::kDegToRad, 1e-12);
    } else {
      EXPECT_DOUBLE_EQ(top.height_m, 0.04);
    }
    const plant::TerrainConfig mid = curriculum_terrain(c, 4, seed);
    EXPECT_EQ(mid.kind, top.kind);  // the seed chooses the kind, the level how hard
    EXPECT_LE(mid.height_m, 0.4 * 0.04 + 1e-12);
  }
  for (int k : kinds) EXPECT_GE(k, 6);  // every kind, about a fifth each
  EXPECT_EQ(next_curriculum_level(c, 3, 0.85, false), 4);
  EXPECT_EQ(next_curriculum_level(c, 3, 0.7, false), 3);
  EXPECT_EQ(next_curriculum_level(c, 3, 0.45, false), 2);
  EXPECT_EQ(next_curriculum_level(c, 3, 0.95, true), 2);
  EXPECT_EQ(next_curriculum_level(c, 3, std::nullopt, false), 3);  // told to stand: no verdict
  EXPECT_EQ(next_curriculum_level(c, 0, 0.1, true), 0);
  EXPECT_EQ(next_curriculum_level(c, c.levels, 1.0, false), c.levels);
  // The env walks the level's ground.
  EnvConfig e = EnvConfig::project_default();
  e.steps = 2;
  e.curriculum.on = true;
  Env env(e);
  env.set_terrain_level(7);
  env.reset(9);
  EXPECT_EQ(plant::terrain_spec(env.episode_spec().plant.terrain), plant::terrain_spec(curriculum_terrain(e.curriculum, 7, 9)));
  env.set_terrain_level(-2);
  EXPECT_EQ(env.terrain_level(), 0);
}

TEST(Env, RejectsWhatItCannotRun) {
  EnvConfig c = EnvConfig::thesis();
  c.sample_s = 0.0005;  // half a tick
  EXPECT_THROW(Env{c}, std::invalid_argument);
  Env env(EnvConfig::thesis());
  EXPECT_THROW(env.step(std::vector<double>{0.0}), std::logic_error);  // before reset
  env.reset(1);
  EXPECT_THROW(env.step(std::vector<double>{0.0}), std::invalid_argument);  // wrong size
  const StepResult r = env.step(std::vector<double>{std::nan(""), 5.0, -5.0});  // clipped, NaN as 0
  EXPECT_TRUE(std::isfinite(r.reward));
}

}  // namespace
}  // namespace boogie::env
