// Offline training against the simulator: episodes collected in worker threads or MPI ranks
// (rollouts.hpp), the agent updated between them, checkpoints that a later run resumes exactly.
//
// Schedule (what makes a run reproducible for a seed and a thread count, whatever the timing and
// wherever the episodes run): in round r the workers each run one episode with a copy of the
// actor as it was when the round began, while the main thread does the gradient updates owed for
// round r − 1's transitions;
// then round r's transitions enter the replay buffer in episode order. Episode k's environment
// and noise are seeded from (seed, k) alone. The thesis' agent updated once per step as it went;
// here a round's updates come one round later (their number is the same, one per step).
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "boogie/env/env.hpp"
#include "boogie/train/agent.hpp"
#include "boogie/train/policy.hpp"

namespace boogie::train {

class BinaryReader;
class Rollouts;

struct TrainPreset {
  std::string name;  ///< "thesis" or "default"
  env::EnvConfig env;
  AgentConfig agent;
  int max_episodes = 2500;  ///< table 6.4
  /// Stop once the mean training reward of the last `stop_window` episodes reaches
  /// `stop_reward` (the thesis: 30 over 500); window 0: no such rule.
  double stop_reward = 30.0;
  int stop_window = 500;
  /// Every `eval_every` episodes, `eval_episodes` noise-free episodes on fixed seeds score the
  /// actor: eq. 4.1 is reported, the training reward (with its shaping) picks the best actor,
  /// which is the run's policy (0: no evaluation, the last actor is).
  int eval_every = 0;
  int eval_episodes = 2;
};

/// "thesis" (table 6.4 exactly) or "default" (docs/ARCHITECTURE.md, "Learning"), for `algo`.
TrainPreset train_preset(const std::string& name, Algo algo);

/// The ground a training environment's episodes walk on, as text: "curriculum" (its terrain
/// curriculum is on) or plant::parse_terrain's spec; what a checkpoint and the MPI workers keep.
std::string training_terrain(const env::EnvConfig& env);
/// Sets it from that text; false (nothing changed) if the text is neither.
bool set_training_terrain(env::EnvConfig& env, const std::string& text);

struct EpisodeRecord {
  int episode = 0;  ///< from 1
  int steps = 0;
  double reward = 0.0;         ///< the training reward (with the preset's shaping, with exploration)
  double thesis_reward = 0.0;  ///< eq. 4.1 of the same episode
  double mean_reward_100 = 0.0;
  std::optional<double> eval_reward;  ///< noise-free eq. 4.1 score, when evaluated after this episode
  int terrain_level = 0;              ///< the curriculum's level it ran at (0 without one)
  double wall_s = 0.0;                ///< since the run began (across resumes)
};

class Trainer {
 public:
  Trainer(const TrainPreset& preset, Algo algo, int threads, std::uint64_t seed, int max_episodes);
  ~Trainer();
  /// Continues the run checkpointed in `dir` (its checkpoint.bin); `max_episodes` > 0 replaces
  /// the budget.
  static std::unique_ptr<Trainer> resume(const std::filesystem::path& dir, int max_episodes = 0);
  /// The same from a checkpoint's bytes; `name` stands for its path in the messages.
  static std::unique_ptr<Trainer> resume_from_bytes(std::string bytes, const std::string& name, int max_episodes = 0);

  enum class End { kBudget, kStopRule, kInterrupted };
  /// Trains until the budget, the stopping rule or `stop`; `on_episode` sees every episode in
  /// order. Writes `dir`/checkpoint.bin, policy.bin and metrics.csv every `checkpoint_every`
  /// episodes and at the end (each atomically).
  End run(const std::filesystem::path& dir, const std::atomic<bool>& stop, const std::function<void(const EpisodeRecord&)>& on_episode,
          int checkpoint_every = 20);

  int episodes_done() const;
  int max_episodes() const;
  std::uint64_t env_steps() const;
  const std::vector<EpisodeRecord>& history() const;
  /// The best-scoring actor if the preset evaluates, else the latest.
  Policy policy() const;
  const TrainPreset& preset() const;
  Algo algo() const;
  void set_provenance(const std::string& text);
  /// The next episodes run in `physics` (fine-tuning: a run trained in one engine goes on in the
  /// other, its networks, replay buffer and budget kept; the checkpoint keeps the new engine; the
  /// best actor is chosen anew by its scores there). Before run().
  void set_physics(plant::Physics physics);
  /// Runs the episodes on `rollouts` (its width must be the run's thread count; it must outlive
  /// run()) instead of the worker threads.
  void use_rollouts(Rollouts& rollouts);

 private:
  struct Impl;
  explicit Trainer(std::unique_ptr<Impl> impl);
  static std::unique_ptr<Trainer> resume(BinaryReader& r, int max_episodes);
  std::unique_ptr<Impl> impl_;
};

}  // namespace boogie::train
