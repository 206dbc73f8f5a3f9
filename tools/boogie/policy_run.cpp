#include "policy_run.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "boogie/train/episode.hpp"

namespace boogie::cli {

env::EnvConfig policy_env(const train::Policy& policy, const walk::WalkSpec& world, bool randomise) {
  env::EnvConfig c = train::env_preset(policy.preset);
  if (c.action_space != policy.action_space) throw std::runtime_error("the policy's action space is not its preset's");
  const env::Randomisation preset_randomisation = c.randomisation;
  c.walk = world;
  c.steps = static_cast<int>(std::lround(world.duration_s / c.sample_s));
  if (c.steps < 1) throw std::runtime_error("a policy walk lasts at least one step (" + std::to_string(c.sample_s) + " s)");
  c.randomisation = randomise ? preset_randomisation : env::Randomisation{};
  return c;
}

PolicyRun run_policy(env::Env& env, const train::Policy& policy, std::uint64_t seed) {
  train::EpisodeOutcome o = train::play_episode(env, policy.actor, seed);
  return {o.thesis_reward, std::move(o.walk)};
}

}  // namespace boogie::cli
