#include "boogie/train/trainer.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "boogie/io/atomic_file.hpp"
#include "boogie/train/binary_io.hpp"
#include "boogie/train/rollouts.hpp"

namespace boogie::train {

namespace {

constexpr char kMagic[9] = "BOOGIECK";
// 2: the training world (its terrain and sim-to-real ranges) after the preset's name.
// 3: and the physics engine after them.
constexpr std::uint32_t kVersion = 3;

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Episode k's seed (environment and noise), and the seeds of the evaluation episodes.
std::uint64_t episode_seed(std::uint64_t seed, std::uint64_t k) { return splitmix(splitmix(seed) ^ k); }
std::uint64_t eval_seed(std::uint64_t seed, std::uint64_t i) { return splitmix(splitmix(seed ^ 0xE7A1E7A1ULL) ^ i); }

}  // namespace

TrainPreset train_preset(const std::string& name, Algo algo) {
  TrainPreset p;
  p.name = name;
  p.env = env_preset(name);
  p.agent.algo = algo;
  if (name == "thesis") return p;  // table 6.4; 400-300 hidden units as the thesis' reference [17]
  // The project's default (docs/ARCHITECTURE.md, "Learning"): small networks (the actor adjusts
  // a gait that already walks), faster targets, Gaussian exploration of a tenth of the range,
  // scoring by noise-free evaluation rather than by the exploring episodes' rewards.
  p.agent.hidden = {64, 64};
  p.agent.actor_lr = 3e-4;
  p.agent.critic_lr = 1e-3;
  p.agent.tau = 5e-3;
  p.agent.replay_capacity = 300'000;
  p.agent.ou_noise = false;
  p.agent.gaussian_sigma = 0.1;
  p.max_episodes = 200;
  p.stop_window = 0;
  p.eval_every = 10;
  p.eval_episodes = 2;  // each holds the commands its seed draws
  return p;
}

std::string training_terrain(const env::EnvConfig& env) {
  return env.curriculum.on ? std::string("curriculum") : plant::terrain_spec(env.walk.plant.terrain);
}

bool set_training_terrain(env::EnvConfig& env, const std::string& text) {
  if (text == "curriculum") {
    env.curriculum.on = true;
    env.walk.plant.terrain = {};
    return true;
  }
  plant::TerrainConfig t;
  if (!plant::parse_terrain(text, t).empty()) return false;
  env.curriculum.on = false;
  env.walk.plant.terrain = t;
  return true;
}

struct Trainer::Impl {
  TrainPreset preset;
  Algo algo;
  int threads;
  std::uint64_t seed;
  int max_episodes;
  std::unique_ptr<Agent> agent;
  std::unique_ptr<ReplayBuffer> replay;
  std::unique_ptr<Rollouts> own_rollouts;  // `threads` worker threads, made at the first round
  Rollouts* rollouts = nullptr;            // these, or use_rollouts()'s
  ReplayBuffer::Batch batch;               // update_once()'s, kept between updates
  std::vector<EpisodeRecord> history;
  double update_credit = 0.0;  // updates owed for the transitions last pushed
  std::uint64_t env_steps = 0;
  std::optional<Mlp> best_actor;
  double best_score = -1e300;
  double wall_before_s = 0.0;  // of earlier runs, when resumed
  int terrain_level = 0;       // the curriculum's, for the next round
  std::string provenance;

  Impl(const TrainPreset& p, Algo a, int t, std::uint64_t s, int max)
      : preset(p), algo(a), threads(t), seed(s), max_episodes(max) {
    check_run(threads, max_episodes);
    preset.agent.algo = a;
    const std::size_t obs = env::observation_size(preset.env.observation, preset.env.action_space);
    const std::size_t act = env::action_size(preset.env.action_space);
    agent = std::make_unique<Agent>(obs, act, preset.agent, splitmix(seed ^ 0xA6E17ULL));
    replay = std::make_unique<ReplayBuffer>(obs, act, preset.agent.replay_capacity);
  }

  static void check_run(int threads, int max_episodes) {
    if (threads < 1 || threads > 64) throw std::invalid_argument("threads must be in 1..64");
    if (max_episodes < 1) throw std::invalid_argument("episodes must be at least 1");
  }

  Rollouts& rollouts_made() {
    if (rollouts == nullptr) {
      own_rollouts = std::make_unique<ThreadRollouts>(preset.env, preset.agent, threads);
      rollouts = own_rollouts.get();
    }
    return *rollouts;
  }

  int done() const { return static_cast<int>(history.size()); }

  /// One of the gradient updates owed, or false if none is.
  bool update_once() {
    if (update_credit < 1.0) return false;
    replay->sample(static_cast<std::size_t>(preset.agent.batch), agent->rng(), batch);
    agent->update(batch);
    update_credit -= 1.0;
    return true;
  }

  /// Noise-free episodes on fixed seeds: the mean eq. 4.1 reward (reported) and the mean
  /// training reward, shaping included (what picks the best actor: eq. 4.1 alone would prefer a
  /// faster gait that hops).
  std::pair<double, double> evaluate(const Mlp& actor) {
    std::vector<EpisodeTask> tasks;
    // Under a curriculum, on fixed ground whatever the level: every other one flat, the rest at
    // the middle level (so that the scores of actors from different levels compare).
    const int middle = preset.env.curriculum.on ? preset.env.curriculum.levels / 2 : 0;
    for (int i = 0; i < preset.eval_episodes; ++i) tasks.push_back({false, eval_seed(seed, static_cast<std::uint64_t>(i)), i % 2 == 0 ? 0 : middle});
    std::vector<double> scores, shaped;
    for (const Collected& c : rollouts_made().run(actor, tasks, [] { return false; })) {
      scores.push_back(c.thesis_reward);
      shaped.push_back(c.total_reward);
    }
    const double n = static_cast<double>(scores.size());
    return {std::accumulate(scores.begin(), scores.end(), 0.0) / n, std::accumulate(shaped.begin(), shaped.end(), 0.0) / n};
  }

  void write_outputs(const std::filesystem::path& dir) {
    save_checkpoint(dir / "checkpoint.bin");
    Policy p = policy();
    save_policy(p, dir / "policy.bin");
    std::string csv = "episode,steps,reward,thesis_reward,mean_reward_100,eval_reward,terrain_level,wall_s\n";
    for (const EpisodeRecord& r : history) {
      char line[256];
      std::snprintf(line, sizeof line, "%d,%d,%.9g,%.9g,%.9g,%s,%d,%.3f\n", r.episode, r.steps, r.reward, r.thesis_reward, r.mean_reward_100,
                    r.eval_reward ? std::to_string(*r.eval_reward).c_str() : "", r.terrain_level, r.wall_s);
      csv += line;
    }
    io::AtomicFile f(dir / "metrics.csv");
    f.write(csv);
    f.commit();
  }

  Policy policy() const {
    Policy p;
    p.preset = preset.name;
    p.action_space = preset.env.action_space;
    p.actor = best_actor ? *best_actor : agent->actor();
    p.provenance = provenance;
    return p;
  }

  void save_checkpoint(const std::filesystem::path& path) {
    BinaryWriter w(kMagic, kVersion);
    w.put_string(preset.name);
    w.put_string(training_terrain(preset.env));
    w.put<std::int32_t>(terrain_level);
    w.put_string(env::sim_to_real_spec(preset.env.sim_to_real));
    w.put_string(plant::physics_name(preset.env.walk.plant.physics));
    w.put<std::uint8_t>(static_cast<std::uint8_t>(algo));
    w.put<std::int32_t>(threads);
    w.put<std::uint64_t>(seed);
    w.put<std::int32_t>(max_episodes);
    w.put<double>(update_credit);
    w.put<std::uint64_t>(env_steps);
    w.put<double>(best_score);
    w.put<std::uint8_t>(best_actor ? 1 : 0);
    if (best_actor) w.put_mlp(*best_actor);
    w.put_string(provenance);
    for (Mlp* n : agent->networks()) w.put_mlp(*n);
    for (Adam* o : agent->optimisers()) {
      w.put<std::uint64_t>(o->step_count());
      for (const Matrix& m : o->moments()) w.put_matrix(m);
      for (const Matrix& v : o->variances()) w.put_matrix(v);
    }
    std::ostringstream rng;
    rng << agent->rng();
    w.put_string(rng.str());
    w.put<std::uint64_t>(agent->updates());
    w.put<std::uint64_t>(replay->head());
    w.put<std::uint64_t>(replay->fill());
    w.put_vector(replay->data());
    w.put<std::uint64_t>(history.size());
    for (const EpisodeRecord& r : history) {
      w.put(r.episode);
      w.put(r.steps);
      w.put(r.reward);
      w.put(r.thesis_reward);
      w.put(r.mean_reward_100);
      w.put<std::uint8_t>(r.eval_reward ? 1 : 0);
      w.put(r.eval_reward.value_or(0.0));
      w.put(r.wall_s);
      w.put<std::int32_t>(r.terrain_level);
    }
    io::AtomicFile f(path);
    f.write(w.finish());
    f.commit();
  }
};

Trainer::Trainer(const TrainPreset& preset, Algo algo, int threads, std::uint64_t seed, int max_episodes)
    : impl_(std::make_unique<Impl>(preset, algo, threads, seed, max_episodes)) {}
Trainer::Trainer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Trainer::~Trainer() = default;

std::unique_ptr<Trainer> Trainer::resume(const std::filesystem::path& dir, int max_episodes) {
  BinaryReader r(dir / "checkpoint.bin", kMagic, kVersion, "checkpoint");
  return resume(r, max_episodes);
}

std::unique_ptr<Trainer> Trainer::resume_from_bytes(std::string bytes, const std::string& name, int max_episodes) {
  BinaryReader r = BinaryReader::from_bytes(std::move(bytes), kMagic, kVersion, "checkpoint '" + name + "'");
  return resume(r, max_episodes);
}

std::unique_ptr<Trainer> Trainer::resume(BinaryReader& r, int max_episodes) {
  const std::string name = r.get_string();
  if (name != "thesis" && name != "default") r.fail("names an unknown preset '" + name + "'");
  const std::string terrain = r.get_string();
  const auto terrain_level = r.get<std::int32_t>();
  const std::string sim_to_real = r.get_string();
  const std::string physics = r.get_string();
  const auto algo_byte = r.get<std::uint8_t>();
  if (algo_byte > static_cast<std::uint8_t>(Algo::kTd3)) r.fail("names an unknown algorithm");
  const auto algo = static_cast<Algo>(algo_byte);
  const auto threads = r.get<std::int32_t>();
  const auto seed = r.get<std::uint64_t>();
  const auto stored_max = r.get<std::int32_t>();
  TrainPreset preset = train_preset(name, algo);
  if (!set_training_terrain(preset.env, terrain)) r.fail("names a bad terrain '" + terrain + "'");
  if (terrain_level < 0 || terrain_level > preset.env.curriculum.levels) r.fail("has a curriculum level out of range");
  if (!plant::parse_physics(physics, preset.env.walk.plant.physics)) r.fail("names an unknown physics engine '" + physics + "'");
  try {
    preset.env.sim_to_real = env::parse_sim_to_real(sim_to_real);
  } catch (const std::invalid_argument& e) {
    r.fail(std::string("has a bad ") + e.what());
  }
  const int max = max_episodes > 0 ? max_episodes : stored_max;
  Impl::check_run(threads, max);
  // The networks are read and their shapes checked against the preset's before the agent (six
  // networks, three optimisers) is built: a checkpoint that does not hold them fails at once.
  const std::vector<std::vector<int>> shapes = Agent::network_sizes(env::observation_size(preset.env.observation, preset.env.action_space),
                                                                    env::action_size(preset.env.action_space), preset.agent);
  const auto update_credit = r.get<double>();
  const auto env_steps = r.get<std::uint64_t>();
  const auto best_score = r.get<double>();
  std::optional<Mlp> best_actor;
  if (r.get<std::uint8_t>() != 0) {
    // What policy() writes out as policy.bin: the actor's shape and tanh output, as that file's
    // reader checks them (accepted unchecked before, and refused only when the policy was loaded).
    best_actor = r.get_mlp();
    if (best_actor->sizes() != shapes[0]) r.fail("has networks of other sizes than its configuration");
    if (best_actor->output() != Output::kTanh) r.fail("has an actor without its tanh output");
  }
  std::string provenance = r.get_string();
  std::vector<Mlp> networks;
  for (const std::vector<int>& sizes : shapes) {
    networks.push_back(r.get_mlp());
    if (networks.back().sizes() != sizes) r.fail("has networks of other sizes than its configuration");
  }
  auto impl = std::make_unique<Impl>(preset, algo, threads, seed, max);
  impl->update_credit = update_credit;
  impl->terrain_level = terrain_level;
  impl->env_steps = env_steps;
  impl->best_score = best_score;
  impl->best_actor = std::move(best_actor);
  impl->provenance = std::move(provenance);
  const std::vector<Mlp*> into = impl->agent->networks();
  for (std::size_t k = 0; k < into.size(); ++k) {
    into[k]->weights() = std::move(networks[k].weights());
    into[k]->biases() = std::move(networks[k].biases());
  }
  for (Adam* o : impl->agent->optimisers()) {
    o->step_count() = r.get<std::uint64_t>();
    for (Matrix& m : o->moments()) {
      Matrix read = r.get_matrix();
      if (read.rows() != m.rows() || read.cols() != m.cols()) r.fail("has optimiser state of another size");
      m = read;
    }
    for (Matrix& v : o->variances()) {
      Matrix read = r.get_matrix();
      if (read.rows() != v.rows() || read.cols() != v.cols()) r.fail("has optimiser state of another size");
      v = read;
    }
  }
  std::istringstream rng(r.get_string());
  rng >> impl->agent->rng();
  if (!rng) r.fail("has an unreadable random state");
  impl->agent->updates() = r.get<std::uint64_t>();
  const auto head = r.get<std::uint64_t>();
  const auto fill = r.get<std::uint64_t>();
  std::vector<float> data = r.get_vector<float>();
  // Until the ring is full the next row goes at `fill`: another head would make the next add()
  // write past the rows `data` holds (found reviewing the checkpoint reader for the fuzz target).
  const bool head_in_ring = fill == impl->replay->capacity() || head == fill;
  if (fill > impl->replay->capacity() || head >= impl->replay->capacity() || !head_in_ring || data.size() < fill * impl->replay->row_size()) {
    r.fail("has an inconsistent replay buffer");
  }
  impl->replay->data() = std::move(data);
  impl->replay->head() = head;
  impl->replay->fill() = fill;
  const auto n = r.get<std::uint64_t>();
  if (n > 10'000'000) r.fail("has an impossible episode count");
  for (std::uint64_t i = 0; i < n; ++i) {
    EpisodeRecord e;
    e.episode = r.get<int>();
    e.steps = r.get<int>();
    e.reward = r.get<double>();
    e.thesis_reward = r.get<double>();
    e.mean_reward_100 = r.get<double>();
    const bool has_eval = r.get<std::uint8_t>() != 0;
    const double eval = r.get<double>();
    if (has_eval) e.eval_reward = eval;
    e.wall_s = r.get<double>();
    e.terrain_level = r.get<std::int32_t>();
    impl->history.push_back(e);
  }
  impl->wall_before_s = impl->history.empty() ? 0.0 : impl->history.back().wall_s;
  return std::unique_ptr<Trainer>(new Trainer(std::move(impl)));
}

Trainer::End Trainer::run(const std::filesystem::path& dir, const std::atomic<bool>& stop,
                          const std::function<void(const EpisodeRecord&)>& on_episode, int checkpoint_every) {
  Impl& m = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  const auto wall = [&] { return m.wall_before_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  int since_checkpoint = 0;
  End end = End::kBudget;
  while (m.done() < m.max_episodes) {
    if (stop) {
      end = End::kInterrupted;
      break;
    }
    const int n = std::min(m.threads, m.max_episodes - m.done());
    const Mlp snapshot = m.agent->actor();  // what this round's episodes act with
    std::vector<EpisodeTask> tasks;
    for (int i = 0; i < n; ++i) tasks.push_back({true, episode_seed(m.seed, static_cast<std::uint64_t>(m.done() + i)), m.terrain_level});
    // The previous round's updates are done meanwhile.
    const std::vector<Collected> round = m.rollouts_made().run(snapshot, tasks, [&m] { return m.update_once(); });
    for (int i = 0; i < n; ++i) {
      const Collected& c = round[static_cast<std::size_t>(i)];
      for (std::size_t s = 0; s < c.reward.size(); ++s) m.replay->add(c.obs[s], c.action[s], c.reward[s], c.next_obs[s], c.terminal[s]);
      m.env_steps += static_cast<std::uint64_t>(c.steps);
      if (m.replay->size() >= m.preset.agent.warmup_steps) m.update_credit += static_cast<double>(c.steps) * m.preset.agent.updates_per_step;
      EpisodeRecord e;
      e.episode = m.done() + 1;
      e.steps = c.steps;
      e.reward = c.total_reward;
      e.thesis_reward = c.thesis_reward;
      e.terrain_level = tasks[static_cast<std::size_t>(i)].terrain_level;
      if (m.preset.env.curriculum.on) m.terrain_level = env::next_curriculum_level(m.preset.env.curriculum, m.terrain_level, c.progress, c.fell);
      const std::size_t from = m.history.size() >= 99 ? m.history.size() - 99 : 0;
      double sum = e.reward;
      for (std::size_t j = from; j < m.history.size(); ++j) sum += m.history[j].reward;
      e.mean_reward_100 = sum / static_cast<double>(m.history.size() - from + 1);
      if (m.preset.eval_every > 0 && e.episode % m.preset.eval_every == 0) {
        const auto [thesis_score, score] = m.evaluate(snapshot);
        e.eval_reward = thesis_score;
        if (score > m.best_score) {
          m.best_score = score;
          m.best_actor = snapshot;
        }
      }
      e.wall_s = wall();
      m.history.push_back(e);
      if (on_episode) on_episode(e);
      ++since_checkpoint;
    }
    if (m.preset.stop_window > 0 && m.done() >= m.preset.stop_window) {
      double sum = 0.0;
      for (std::size_t j = m.history.size() - static_cast<std::size_t>(m.preset.stop_window); j < m.history.size(); ++j) sum += m.history[j].reward;
      if (sum / m.preset.stop_window >= m.preset.stop_reward) {
        end = End::kStopRule;
        break;
      }
    }
    if (since_checkpoint >= checkpoint_every) {
      m.write_outputs(dir);
      since_checkpoint = 0;
    }
  }
  m.write_outputs(dir);
  return end;
}

int Trainer::episodes_done() const { return impl_->done(); }
int Trainer::max_episodes() const { return impl_->max_episodes; }
std::uint64_t Trainer::env_steps() const { return impl_->env_steps; }
const std::vector<EpisodeRecord>& Trainer::history() const { return impl_->history; }
Policy Trainer::policy() const { return impl_->policy(); }
const TrainPreset& Trainer::preset() const { return impl_->preset; }
Algo Trainer::algo() const { return impl_->algo; }
void Trainer::set_physics(plant::Physics physics) {
  if (impl_->rollouts != nullptr) throw std::logic_error("set_physics after the run began");
  impl_->preset.env.walk.plant.physics = physics;
  // The best actor is chosen anew, by its scores in the engine it goes on in.
  impl_->best_score = -1e300;
}

void Trainer::use_rollouts(Rollouts& rollouts) {
  if (rollouts.width() != impl_->threads) {
    throw std::invalid_argument("the run collects " + std::to_string(impl_->threads) + " episodes at a time (its --threads), the rollouts " +
                                std::to_string(rollouts.width()) + " (under mpirun: -np " + std::to_string(impl_->threads + 1) + ")");
  }
  impl_->rollouts = &rollouts;
}
void Trainer::set_provenance(const std::string& text) { impl_->provenance = text; }

}  // namespace boogie::train
