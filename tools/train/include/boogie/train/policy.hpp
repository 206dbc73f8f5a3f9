// A trained policy as a file: the actor network and what it was trained against (the preset,
// which fixes the environment's observation, action mapping and controller), with a provenance
// line (command, seed, commit). Inference only.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "boogie/env/env.hpp"
#include "boogie/train/mlp.hpp"

namespace boogie::train {

/// The environment a preset trains in: "thesis" or "default" (env::EnvConfig::thesis() /
/// project_default()). Throws std::runtime_error for another name.
env::EnvConfig env_preset(const std::string& name);

struct Policy {
  std::string preset;  ///< "thesis" or "default"
  env::ActionSpace action_space = env::ActionSpace::kTripod;
  Mlp actor;
  std::string provenance;

  /// π(obs) in [−1, 1]; throws std::invalid_argument if obs has the wrong size.
  std::vector<double> act(const std::vector<double>& obs) const;
  std::size_t observation_size() const { return static_cast<std::size_t>(actor.sizes().front()); }
  std::size_t action_size() const { return static_cast<std::size_t>(actor.sizes().back()); }
};

/// The preset a policy runs in: its own, observing as its action space says — the default
/// preset's policies from before the command (kTripod) observe none and hear no sampled commands.
/// std::runtime_error if the action sizes differ.
env::EnvConfig policy_preset(const Policy& p);

/// Writes atomically (a temporary, then renamed): a failure leaves what was there.
void save_policy(const Policy& p, const std::filesystem::path& path);
/// Reads and checks it: magic, version, CRC, the preset, and that the network's sizes are the
/// environment's observation and action sizes.
Policy load_policy(const std::filesystem::path& path);
/// The same from a policy file's bytes; `name` stands for its path in the messages.
Policy parse_policy(std::string bytes, const std::string& name);

}  // namespace boogie::train
