// DDPG (Lillicrap et al.; the thesis' agent, 4.2 and table 6.4) and TD3 (Fujimoto et al.: clipped
// double Q, delayed policy updates, target policy smoothing), with their replay buffer and
// exploration noise.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "boogie/train/mlp.hpp"

namespace boogie::train {

enum class Algo : std::uint8_t { kDdpg, kTd3 };

struct AgentConfig {
  Algo algo = Algo::kDdpg;
  std::vector<int> hidden{400, 300};  ///< sizes of the two hidden layers (three FC layers, fig. 4.2)
  double critic_lr = 1e-3;            ///< table 6.4
  double actor_lr = 1e-4;             ///< table 6.4
  double tau = 1e-3;                  ///< soft target update rate κ, table 6.4
  int batch = 128;                    ///< table 6.4
  double updates_per_step = 1.0;      ///< table 6.4
  double gamma = 0.99;                ///< table 6.4
  std::size_t replay_capacity = 1'000'000;
  std::size_t warmup_steps = 1000;    ///< no updates before the buffer holds this many
  // Exploration (added to the actor's output, then clipped to [−1, 1]).
  bool ou_noise = true;               ///< Ornstein-Uhlenbeck (table 6.4); otherwise Gaussian
  double ou_theta = 0.15, ou_mu = 0.0, ou_sigma = 0.3;  ///< table 6.4
  double ou_dt_s = 0.05;              ///< the agent's sample time, as MATLAB's OU noise uses it
  double gaussian_sigma = 0.1;
  // TD3
  double target_noise = 0.2;          ///< target policy smoothing σ
  double target_noise_clip = 0.5;
  int policy_delay = 2;
};

/// Transitions, oldest overwritten once full. Stored as float (a million 80-wide transitions
/// would take 1.3 GB in double); sampled batches come back as double.
class ReplayBuffer {
 public:
  ReplayBuffer(std::size_t obs_size, std::size_t action_size, std::size_t capacity);
  void add(const std::vector<double>& obs, const std::vector<double>& action, double reward, const std::vector<double>& next_obs, bool terminal);
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }

  struct Batch {
    Matrix obs, action, next_obs;
    Vector reward, not_terminal;
  };
  void sample(std::size_t n, std::mt19937_64& rng, Batch& out) const;

  // Serialisation (checkpoints): the raw rows and the ring's position.
  std::vector<float>& data() { return data_; }
  std::size_t& head() { return head_; }
  std::size_t& fill() { return size_; }
  std::size_t row_size() const { return row_; }

 private:
  std::size_t obs_, act_, row_, capacity_;
  std::size_t head_ = 0, size_ = 0;
  std::vector<float> data_;  // rows: obs, action, reward, next_obs, terminal
};

/// Ornstein-Uhlenbeck: x ← x + θ(μ − x)·dt + σ·√dt·N(0, 1), per action element.
class OuNoise {
 public:
  OuNoise(std::size_t n, double theta, double mu, double sigma, double dt) : x_(n, mu), theta_(theta), mu_(mu), sigma_(sigma), dt_(dt) {}
  const std::vector<double>& sample(std::mt19937_64& rng);
  void reset() { std::fill(x_.begin(), x_.end(), mu_); }

 private:
  std::vector<double> x_;
  double theta_, mu_, sigma_, dt_;
};

class Agent {
 public:
  Agent(std::size_t obs_size, std::size_t action_size, const AgentConfig& config, std::uint64_t seed);
  /// The layer sizes of the networks the constructor builds, in networks()' order (a checkpoint's
  /// are checked against them before an agent is built).
  static std::vector<std::vector<int>> network_sizes(std::size_t obs_size, std::size_t action_size, const AgentConfig& config);

  /// The deterministic policy π(s), in [−1, 1].
  std::vector<double> act(const std::vector<double>& obs) const;
  /// One gradient step on a batch: the critic(s), and (every policy_delay for TD3) the actor
  /// and the targets.
  void update(const ReplayBuffer::Batch& batch);

  const AgentConfig& config() const { return config_; }
  Mlp& actor() { return actor_; }
  const Mlp& actor() const { return actor_; }
  /// Every network and optimiser, in a fixed order (serialisation).
  std::vector<Mlp*> networks();
  std::vector<Adam*> optimisers();
  std::mt19937_64& rng() { return rng_; }
  std::uint64_t& updates() { return updates_; }
  double last_critic_loss() const { return critic_loss_; }

 private:
  void update_critic(Mlp& critic, Adam& opt, const Matrix& sa, const Vector& y);

  AgentConfig config_;
  std::size_t obs_, act_;
  std::mt19937_64 rng_;
  Mlp actor_, actor_target_, critic1_, critic1_target_, critic2_, critic2_target_;
  Adam actor_opt_, critic1_opt_, critic2_opt_;
  std::uint64_t updates_ = 0;
  double critic_loss_ = 0.0;
};

}  // namespace boogie::train
