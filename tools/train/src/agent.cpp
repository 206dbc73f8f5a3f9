#include "boogie/train/agent.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace boogie::train {

ReplayBuffer::ReplayBuffer(std::size_t obs_size, std::size_t action_size, std::size_t capacity)
    : obs_(obs_size), act_(action_size), row_(2 * obs_size + action_size + 2), capacity_(capacity) {
  if (capacity == 0) throw std::invalid_argument("replay buffer: capacity must be positive");
}

void ReplayBuffer::add(const std::vector<double>& obs, const std::vector<double>& action, double reward,
                       const std::vector<double>& next_obs, bool terminal) {
  if (data_.size() < std::min(capacity_, size_ + 1) * row_) data_.resize(std::min(capacity_, std::max<std::size_t>(1024, 2 * (size_ + 1))) * row_);
  float* r = data_.data() + head_ * row_;
  for (std::size_t i = 0; i < obs_; ++i) *r++ = static_cast<float>(obs[i]);
  for (std::size_t i = 0; i < act_; ++i) *r++ = static_cast<float>(action[i]);
  *r++ = static_cast<float>(reward);
  for (std::size_t i = 0; i < obs_; ++i) *r++ = static_cast<float>(next_obs[i]);
  *r = terminal ? 1.0f : 0.0f;
  head_ = (head_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

void ReplayBuffer::sample(std::size_t n, std::mt19937_64& rng, Batch& out) const {
  const auto cols = static_cast<Eigen::Index>(n);
  out.obs.resize(static_cast<Eigen::Index>(obs_), cols);
  out.next_obs.resize(static_cast<Eigen::Index>(obs_), cols);
  out.action.resize(static_cast<Eigen::Index>(act_), cols);
  out.reward.resize(cols);
  out.not_terminal.resize(cols);
  std::uniform_int_distribution<std::size_t> pick(0, size_ - 1);
  for (Eigen::Index c = 0; c < cols; ++c) {
    const float* r = data_.data() + pick(rng) * row_;
    for (std::size_t i = 0; i < obs_; ++i) out.obs(static_cast<Eigen::Index>(i), c) = *r++;
    for (std::size_t i = 0; i < act_; ++i) out.action(static_cast<Eigen::Index>(i), c) = *r++;
    out.reward[c] = *r++;
    for (std::size_t i = 0; i < obs_; ++i) out.next_obs(static_cast<Eigen::Index>(i), c) = *r++;
    out.not_terminal[c] = 1.0 - *r;
  }
}

const std::vector<double>& OuNoise::sample(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (double& x : x_) x += theta_ * (mu_ - x) * dt_ + sigma_ * std::sqrt(dt_) * n(rng);
  return x_;
}

std::vector<std::vector<int>> Agent::network_sizes(std::size_t obs_size, std::size_t action_size, const AgentConfig& config) {
  std::vector<int> actor_sizes{static_cast<int>(obs_size)};
  std::vector<int> critic_sizes{static_cast<int>(obs_size + action_size)};
  for (int h : config.hidden) {
    actor_sizes.push_back(h);
    critic_sizes.push_back(h);
  }
  actor_sizes.push_back(static_cast<int>(action_size));
  critic_sizes.push_back(1);
  // networks(): actor, its target, critic 1, its target, critic 2, its target.
  return {actor_sizes, actor_sizes, critic_sizes, critic_sizes, critic_sizes, critic_sizes};
}

Agent::Agent(std::size_t obs_size, std::size_t action_size, const AgentConfig& config, std::uint64_t seed)
    : config_(config), obs_(obs_size), act_(action_size), rng_(seed) {
  if (config.hidden.empty()) throw std::invalid_argument("agent: needs hidden layers");
  const std::vector<std::vector<int>> sizes = network_sizes(obs_size, action_size, config);
  actor_ = Mlp(sizes[0], Output::kTanh, rng_);
  critic1_ = Mlp(sizes[2], Output::kLinear, rng_);
  critic2_ = Mlp(sizes[4], Output::kLinear, rng_);
  actor_target_ = actor_;
  critic1_target_ = critic1_;
  critic2_target_ = critic2_;
  actor_opt_ = Adam(actor_, config.actor_lr);
  critic1_opt_ = Adam(critic1_, config.critic_lr);
  critic2_opt_ = Adam(critic2_, config.critic_lr);
}

std::vector<double> Agent::act(const std::vector<double>& obs) const { return actor_.predict(obs); }

std::vector<Mlp*> Agent::networks() { return {&actor_, &actor_target_, &critic1_, &critic1_target_, &critic2_, &critic2_target_}; }
std::vector<Adam*> Agent::optimisers() { return {&actor_opt_, &critic1_opt_, &critic2_opt_}; }

void Agent::update_critic(Mlp& critic, Adam& opt, const Matrix& sa, const Vector& y) {
  const Matrix& q = critic.forward(sa);
  const Matrix err = q - y.transpose();
  critic_loss_ = err.squaredNorm() / static_cast<double>(err.cols());
  critic.backward(2.0 * err / static_cast<double>(err.cols()));
  opt.step(critic);
}

void Agent::update(const ReplayBuffer::Batch& b) {
  const Eigen::Index n = b.obs.cols();
  const auto obs = static_cast<Eigen::Index>(obs_);
  const auto act = static_cast<Eigen::Index>(act_);
  // Targets: Y = r + γ·(1 − terminal)·Q'(s', π'(s')).
  Matrix next_action = actor_target_.predict(b.next_obs);
  if (config_.algo == Algo::kTd3) {  // target policy smoothing
    std::normal_distribution<double> noise(0.0, config_.target_noise);
    for (Eigen::Index i = 0; i < next_action.size(); ++i) {
      const double e = std::clamp(noise(rng_), -config_.target_noise_clip, config_.target_noise_clip);
      next_action.data()[i] = std::clamp(next_action.data()[i] + e, -1.0, 1.0);
    }
  }
  Matrix next_sa(obs + act, n);
  next_sa << b.next_obs, next_action;
  Vector q_next = critic1_target_.predict(next_sa).transpose();
  if (config_.algo == Algo::kTd3) q_next = q_next.cwiseMin(Vector(critic2_target_.predict(next_sa).transpose()));  // clipped double Q
  const Vector y = b.reward + config_.gamma * b.not_terminal.cwiseProduct(q_next);

  Matrix sa(obs + act, n);
  sa << b.obs, b.action;
  update_critic(critic1_, critic1_opt_, sa, y);
  if (config_.algo == Algo::kTd3) update_critic(critic2_, critic2_opt_, sa, y);
  ++updates_;
  if (config_.algo == Algo::kTd3 && updates_ % static_cast<std::uint64_t>(config_.policy_delay) != 0) return;

  // The actor: ascend Q(s, π(s)), the gradient through the critic's action input.
  const Matrix& pi = actor_.forward(b.obs);
  Matrix s_pi(obs + act, n);
  s_pi << b.obs, pi;
  critic1_.forward(s_pi);
  const Matrix d_input = critic1_.backward(Matrix::Constant(1, n, -1.0 / static_cast<double>(n)), false);
  actor_.backward(d_input.bottomRows(act));
  actor_opt_.step(actor_);

  actor_target_.soft_update(actor_, config_.tau);
  critic1_target_.soft_update(critic1_, config_.tau);
  if (config_.algo == Algo::kTd3) critic2_target_.soft_update(critic2_, config_.tau);
}

}  // namespace boogie::train
