// Where a training round's episodes run: worker threads in this process (ThreadRollouts), or
// MPI ranks on this machine or others (MpiRollouts, mpi_rollouts.hpp). An episode's result
// depends only on its task (seed, exploration or not) and the actor, not on where it ran, so the
// trainer's schedule gives the same run whichever rollouts carry it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "boogie/env/env.hpp"
#include "boogie/train/agent.hpp"
#include "boogie/train/mlp.hpp"

namespace boogie::train {

/// One episode to run: a training episode (exploration noise on, its transitions kept) or a
/// noise-free evaluation episode, and the seed of its environment and noise.
struct EpisodeTask {
  bool explore = true;
  std::uint64_t seed = 0;
  int terrain_level = 0;  ///< the curriculum's level it runs at (env::TerrainCurriculum; off: unused)
};

/// What an episode gave: its transitions (training episodes only) and its rewards.
struct Collected {
  std::vector<std::vector<double>> obs, action, next_obs;
  std::vector<double> reward;
  std::vector<bool> terminal;
  double total_reward = 0.0;   ///< the training reward summed (eq. 4.1 plus shaping)
  double thesis_reward = 0.0;  ///< eq. 4.1 summed
  int steps = 0;
  std::optional<double> progress;  ///< walk::command_progress of the episode
  bool fell = false;
};

/// Runs `task` with `actor` in `env`; the exploration noise is `cfg`'s.
Collected collect_episode(env::Env& env, const Mlp& actor, const AgentConfig& cfg, const EpisodeTask& task);

class Rollouts {
 public:
  virtual ~Rollouts() = default;
  /// How many episodes run at once: a round's size in the trainer's schedule.
  virtual int width() const = 0;
  /// Runs every task with `actor` and returns their results in task order. Meanwhile calls
  /// `update` (one gradient update; false once none is owed) until it returns false, and returns
  /// only after that.
  virtual std::vector<Collected> run(const Mlp& actor, const std::vector<EpisodeTask>& tasks, const std::function<bool()>& update) = 0;
};

/// Episodes in `threads` worker threads of this process, each with an environment of its own;
/// the calling thread does the updates.
class ThreadRollouts final : public Rollouts {
 public:
  ThreadRollouts(const env::EnvConfig& env, const AgentConfig& agent, int threads);
  int width() const override { return static_cast<int>(envs_.size()); }
  std::vector<Collected> run(const Mlp& actor, const std::vector<EpisodeTask>& tasks, const std::function<bool()>& update) override;

 private:
  AgentConfig agent_;
  std::vector<std::unique_ptr<env::Env>> envs_;
};

}  // namespace boogie::train
