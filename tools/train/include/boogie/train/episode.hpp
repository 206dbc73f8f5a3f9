// One episode of an actor in the environment: the loop training, evaluation and `boogie walk
// --policy` share.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "boogie/env/env.hpp"
#include "boogie/train/mlp.hpp"

namespace boogie::train {

struct EpisodeOutcome {
  double reward = 0.0;         ///< the training reward summed (eq. 4.1 plus shaping)
  double thesis_reward = 0.0;  ///< eq. 4.1 summed
  int steps = 0;
  walk::WalkResult walk;       ///< the episode's summary and trace
};

/// Changes an action before it is applied (exploration noise), in place.
using Perturb = std::function<void(std::vector<double>& action)>;
/// Sees every transition: observation, the action applied, its result, the next observation.
using OnStep = std::function<void(const std::vector<double>& obs, const std::vector<double>& action, const env::StepResult& r,
                                  const std::vector<double>& next_obs)>;

/// Resets `env` with `seed` and runs `actor` until the episode is done.
EpisodeOutcome play_episode(env::Env& env, const Mlp& actor, std::uint64_t seed, const Perturb& perturb = {}, const OnStep& on_step = {});

}  // namespace boogie::train
