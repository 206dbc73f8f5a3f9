// Running a trained policy: the environment it acts in and one episode of it, shared by
// `boogie walk --policy` and `boogie eval`.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>
#include <memory>
#include <string>

#include "boogie/env/env.hpp"
#include "boogie/telemetry/lcm_log.hpp"
#include <CLI/CLI.hpp>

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

/// One episode of `policy` in `env`, the randomisation drawn from `seed`; `on_action` sees each
/// step's action (in [−1, 1]).
PolicyRun run_policy(env::Env& env, const train::Policy& policy, std::uint64_t seed,
                     const std::function<void(const std::vector<double>&)>& on_action = {});
/// One episode of `env` given `action` every step, or none (empty) when its firmware runs its own
/// (exported) policy; `on_action` sees each step's action in force (env::StepResult::action).
PolicyRun run_fixed_action(env::Env& env, std::uint64_t seed, std::span<const double> action = {},
                           const std::function<void(const std::vector<double>&)>& on_action = {});

/// One noise-free episode of `policy` on its preset's environment (no randomisation, the episode
/// drawn from `seed`), its whole record into `log`: every tick's trunk, joints, torques and CPG,
/// each step's action and reward terms (not committed).
void record_policy_episode(const train::Policy& policy, std::uint64_t seed, telemetry::Publisher& log);

/// Whether `path` holds an exported policy (a blob of `boogie export`) rather than a trained one.
bool is_exported_policy(const std::string& path);
/// Loads an exported policy; a trained policy file gets a message saying how to export it.
std::shared_ptr<const fw::QuantisedPolicy> load_exported_policy(const std::string& path);

/// --policy of a command that runs the firmware (`boogie walk`, `boogie sim`, `boogie fw`): an
/// exported policy file, "none" (the CPG with fixed μ and lags), or "default": the shipped
/// policies/default.bqn wherever it fits (the tripod CPG, without --mu or --theta-hk, on the
/// default preset; elsewhere it steps aside).
struct FirmwarePolicyOptions {
  std::string policy = "default";
  bool fixed_cpg_asked = false;  ///< --mu or --theta-hk was given
  bool preset_given = false;     ///< --preset was given
};

/// Registers --policy on `cmd` (`help` before the common text), and before `cmd`'s callback
/// runs notes in `options` which of --mu, --theta-hk and --preset were given.
void add_firmware_policy_option(CLI::App& cmd, FirmwarePolicyOptions& options, const std::string& help = "");

struct FirmwarePolicy {
  std::shared_ptr<const fw::QuantisedPolicy> policy;  ///< null: none
  std::string path;                                   ///< where it came from
};

/// The policy `options` asks for, or null; with one, `control`'s preset becomes the default one,
/// which the policy was trained on. Throws for a file that cannot drive the walk asked for.
FirmwarePolicy firmware_policy(const FirmwarePolicyOptions& options, ControlOptions& control);

}  // namespace boogie::cli
