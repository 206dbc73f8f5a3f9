// Running a trained policy: the environment it acts in and one episode of it, shared by
// `boogie walk --policy` and `boogie eval`.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "boogie/env/env.hpp"
#include "options.hpp"
#include "boogie/fw/policy_blob.hpp"
#include "boogie/train/policy.hpp"

namespace boogie::cli {

/// The policy's preset environment (its action mapping and reward) around the walk `world`
/// (controller, plant, sensors, path to the firmware, duration: steps = duration / T_sample).
/// `randomise`: keep the preset's per-episode randomisation (evaluation), or not (a walk).
env::EnvConfig policy_env(const train::Policy& policy, const walk::WalkSpec& world, bool randomise);

struct PolicyRun {
  double thesis_reward = 0.0;  ///< eq. 4.1 summed over the episode
  walk::WalkResult result;
};

/// One episode of `policy` in `env`, the randomisation drawn from `seed`.
PolicyRun run_policy(env::Env& env, const train::Policy& policy, std::uint64_t seed);
/// One episode of `env` whose firmware runs its own (exported) policy.
PolicyRun run_firmware_policy(env::Env& env, std::uint64_t seed);

/// Whether `path` holds an exported policy (a blob of `boogie export`) rather than a trained one.
bool is_exported_policy(const std::string& path);
/// Loads an exported policy; a trained policy file gets a message saying how to export it.
std::shared_ptr<const fw::QuantisedPolicy> load_exported_policy(const std::string& path);

/// What a command that runs the firmware (`boogie walk`, `boogie fw`) does with --policy
/// `policy`: an exported policy file, "none" (the CPG with fixed μ and lags), or "default": the
/// shipped policies/default.bqn wherever it fits (the tripod CPG, without --mu or --theta-hk, on
/// the default preset; elsewhere it steps aside). Returns the policy to run, or null; with one,
/// `control`'s preset becomes the default one, which the policy was trained on. Throws for a
/// file that cannot drive the walk asked for. `fixed_cpg_asked`: --mu or --theta-hk was given;
/// `preset_given`: --preset was.
struct FirmwarePolicy {
  std::shared_ptr<const fw::QuantisedPolicy> policy;  ///< null: none
  std::string path;                                   ///< where it came from
};
FirmwarePolicy firmware_policy(const std::string& policy, ControlOptions& control, bool fixed_cpg_asked, bool preset_given);

/// The help text of --policy for such a command.
std::string firmware_policy_help();

}  // namespace boogie::cli
