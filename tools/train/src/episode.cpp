#include "boogie/train/episode.hpp"

namespace boogie::train {

EpisodeOutcome play_episode(env::Env& env, const Mlp& actor, std::uint64_t seed, const Perturb& perturb, const OnStep& on_step) {
  EpisodeOutcome out;
  std::vector<double> obs = env.reset(seed);
  for (;;) {
    std::vector<double> a = actor.predict(obs);
    if (perturb) perturb(a);
    const env::StepResult r = env.step(a);
    out.reward += r.reward;
    out.thesis_reward += r.thesis_reward;
    ++out.steps;
    if (on_step) on_step(obs, a, r, env.observation());
    obs = env.observation();
    if (r.done) break;
  }
  out.walk = env.finish();
  return out;
}

}  // namespace boogie::train
