#include "boogie/train/rollouts.hpp"

#include <algorithm>
#include <random>
#include <thread>

#include "boogie/train/episode.hpp"

namespace boogie::train {

Collected collect_episode(env::Env& e, const Mlp& actor, const AgentConfig& cfg, const EpisodeTask& task) {
  Collected c;
  std::mt19937_64 rng(task.seed);
  OuNoise ou(e.action_size(), cfg.ou_theta, cfg.ou_mu, cfg.ou_sigma, cfg.ou_dt_s);
  std::normal_distribution<double> gauss(0.0, cfg.gaussian_sigma);
  const Perturb explore = [&](std::vector<double>& a) {
    const std::vector<double>* n = cfg.ou_noise ? &ou.sample(rng) : nullptr;
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = std::clamp(a[i] + (n ? (*n)[i] : gauss(rng)), -1.0, 1.0);
  };
  const OnStep keep = [&](const std::vector<double>& obs, const std::vector<double>& a, const env::StepResult& r, const std::vector<double>& next) {
    c.obs.push_back(obs);
    c.action.push_back(a);
    c.reward.push_back(r.reward);
    c.next_obs.push_back(next);
    c.terminal.push_back(r.terminal);
  };
  e.set_terrain_level(task.terrain_level);
  const EpisodeOutcome o = play_episode(e, actor, task.seed, task.explore ? explore : Perturb{}, task.explore ? keep : OnStep{});
  c.total_reward = o.reward;
  c.thesis_reward = o.thesis_reward;
  c.steps = o.steps;
  c.progress = walk::command_progress(o.walk.summary);
  c.fell = o.walk.summary.fell;
  return c;
}

ThreadRollouts::ThreadRollouts(const env::EnvConfig& env, const AgentConfig& agent, int threads) : agent_(agent) {
  for (int i = 0; i < threads; ++i) envs_.push_back(std::make_unique<env::Env>(env));
}

std::vector<Collected> ThreadRollouts::run(const Mlp& actor, const std::vector<EpisodeTask>& tasks, const std::function<bool()>& update) {
  std::vector<Collected> out(tasks.size());
  for (std::size_t first = 0; first < tasks.size(); first += envs_.size()) {
    std::vector<std::thread> pool;
    for (std::size_t i = first; i < std::min(tasks.size(), first + envs_.size()); ++i) {
      pool.emplace_back([&, i] { out[i] = collect_episode(*envs_[i - first], actor, agent_, tasks[i]); });
    }
    if (first == 0) {
      while (update()) {
      }
    }
    for (auto& t : pool) t.join();
  }
  return out;
}

}  // namespace boogie::train
