#include "policy_run.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "boogie/train/episode.hpp"
#include "walk_telemetry.hpp"

namespace boogie::cli {

env::EnvConfig policy_env(const train::Policy& policy, const walk::WalkSpec& world, bool randomise) {
  env::EnvConfig c = train::policy_preset(policy);
  c.commands.on = false;  // an evaluation draws no commands: it holds world.host's, or none
  const env::Randomisation preset_randomisation = c.randomisation;
  c.walk = world;
  c.steps = static_cast<int>(std::lround(world.duration_s / c.sample_s));
  if (c.steps < 1) throw std::runtime_error("a policy walk lasts at least one step (" + std::to_string(c.sample_s) + " s)");
  c.randomisation = randomise ? preset_randomisation : env::Randomisation{};
  return c;
}

PolicyRun run_policy(env::Env& env, const train::Policy& policy, std::uint64_t seed,
                     const std::function<void(const std::vector<double>&)>& on_action) {
  train::OnStep on_step;
  if (on_action) on_step = [&](const std::vector<double>&, const std::vector<double>& a, const env::StepResult&, const std::vector<double>&) { on_action(a); };
  train::EpisodeOutcome o = train::play_episode(env, policy.actor, seed, {}, on_step);
  return {o.thesis_reward, std::move(o.walk)};
}

PolicyRun run_fixed_action(env::Env& env, std::uint64_t seed, std::span<const double> action,
                           const std::function<void(const std::vector<double>&)>& on_action) {
  PolicyRun run;
  env.reset(seed);
  for (;;) {
    const env::StepResult r = env.step(action);
    run.thesis_reward += r.thesis_reward;
    if (on_action && !r.action.empty()) on_action(r.action);
    if (r.done) break;
  }
  run.result = env.finish();
  return run;
}

void record_policy_episode(const train::Policy& policy, std::uint64_t seed, telemetry::Publisher& log) {
  env::EnvConfig c = train::policy_preset(policy);
  c.walk.max_trace_samples = 200000;  // every tick
  c.randomisation = {};
  env::Env env(c);
  struct Step {
    double start_s;  // the action took effect then; the step's reward is at its end
    env::StepResult result;
    std::vector<double> action;
    core::CpgInput<double> input;
  };
  std::vector<Step> steps;
  const train::OnStep on_step = [&](const std::vector<double>&, const std::vector<double>& action, const env::StepResult& r,
                                    const std::vector<double>&) {
    steps.push_back({static_cast<double>(steps.size()) * c.sample_s, r, action, env.cpg_input()});
  };
  const walk::WalkResult result = train::play_episode(env, policy.actor, seed, {}, on_step).walk;
  // In time order: each action as it takes effect, each step's reward once it ends.
  WalkTelemetry t({&log}, WalkTelemetry::Reward::kFromEnv);
  plant::PlantConfig world = c.walk.plant;
  world.terrain.seed = seed;  // as the environment draws each episode's ground
  t.world(world);
  std::size_t next_action = 0, next_reward = 0;
  for (const walk::WalkSample& s : result.trace) {
    for (; next_action < steps.size() && steps[next_action].start_s <= s.t_s; ++next_action) {
      t.policy_action(steps[next_action].start_s, steps[next_action].action, steps[next_action].input);
    }
    t.sample(s);
    for (; next_reward < steps.size() && steps[next_reward].start_s + c.sample_s <= s.t_s + 1e-9; ++next_reward) {
      t.step(steps[next_reward].start_s + c.sample_s, steps[next_reward].result);
    }
  }
  for (; next_reward < steps.size(); ++next_reward) t.step(result.summary.sim_time_s, steps[next_reward].result);  // ended early
  t.finish(result);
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

void add_firmware_policy_option(CLI::App& cmd, FirmwarePolicyOptions& o, const std::string& help) {
  cmd.add_option("--policy", o.policy,
                 help + "an exported policy (boogie export's policy.bqn) that the firmware runs at 20 Hz to set the CPG's amplitude "
                        "and lags; none: the CPG with fixed --mu and --theta-hk; default: the shipped " + std::string(BOOGIE_DEFAULT_POLICY) +
                        " for the tripod CPG (not with another gait, --controller validation, --mu, --theta-hk or --preset thesis)")
      ->capture_default_str();
  cmd.parse_complete_callback([&cmd, &o] {
    o.fixed_cpg_asked = cmd.count("--mu") + cmd.count("--theta-hk") > 0;
    o.preset_given = cmd.count("--preset") > 0;
  });
}

FirmwarePolicy firmware_policy(const FirmwarePolicyOptions& o, ControlOptions& control) {
  if (o.policy == "none") return {};
  const bool explicit_file = o.policy != "default";
  const std::string path = explicit_file ? o.policy : std::string(BOOGIE_DEFAULT_POLICY);
  const auto refuse = [&](const std::string& why) -> FirmwarePolicy {
    if (explicit_file) throw std::runtime_error("--policy " + o.policy + ": " + why);
    return {};  // the default policy steps aside
  };
  if (control.controller != "cpg") return refuse("a policy drives the CPG, not --controller " + control.controller);
  if (control.gait.gait != "tripod") return refuse("the policy sets the tripod's lags, not the " + control.gait.gait + "'s");
  if (o.fixed_cpg_asked) return refuse("--mu and --theta-hk are the policy's to set (--policy none fixes them)");
  if (o.preset_given && control.gait.preset != "default") {
    return refuse("--preset " + control.gait.preset + ": an exported policy runs on the default preset's controller, which it was trained with");
  }
  if (!explicit_file && !std::filesystem::exists(path)) return {};
  FirmwarePolicy chosen{load_exported_policy(path), path};
  control.gait.preset = "default";
  return chosen;
}

}  // namespace boogie::cli
