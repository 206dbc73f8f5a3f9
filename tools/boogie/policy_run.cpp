#include "policy_run.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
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

PolicyRun run_firmware_policy(env::Env& env, std::uint64_t seed) {
  PolicyRun run;
  env.reset(seed);
  for (;;) {
    const env::StepResult r = env.step({});
    run.thesis_reward += r.thesis_reward;
    if (r.done) break;
  }
  run.result = env.finish();
  return run;
}

namespace {

/// The first 8 bytes of a file (empty if it has fewer).
std::string file_magic(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, sizeof magic);
  return in ? std::string(magic, sizeof magic) : std::string();
}

}  // namespace

bool is_exported_policy(const std::string& path) { return file_magic(path) == fw::kPolicyBlobMagic; }

std::shared_ptr<const fw::QuantisedPolicy> load_exported_policy(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error("--policy " + path + ": no such file");
  if (file_magic(path) == "BOOGIEPL") {
    throw std::runtime_error("--policy " + path + " is a trained policy; the firmware runs exported ones: boogie export --policy " + path +
                             " --out DIR, then --policy DIR/policy.bqn");
  }
  return std::make_shared<const fw::QuantisedPolicy>(fw::load_policy_blob(path));
}

}  // namespace boogie::cli
