// The learning side's throughput: environment steps per second, one environment per thread (the
// training's rollout workers each own one), and the agent's gradient updates per second at the
// default preset's networks and batch. Counters: `steps_per_s` (all threads together) and
// `updates_per_s`.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "boogie/env/env.hpp"
#include "boogie/train/agent.hpp"
#include "boogie/train/trainer.hpp"

namespace {

/// The default preset (`boogie train`'s): its environment and agent.
const boogie::train::TrainPreset& preset() {
  static const boogie::train::TrainPreset p = boogie::train::train_preset("default", boogie::train::Algo::kTd3);
  return p;
}

/// Environment steps with a fixed mid-range action (the action's cost is the policy's, not here);
/// arg: the engine (0 ODE, 1 MuJoCo), side by side in one run (issue 23's training figure).
void BM_EnvStep(benchmark::State& state) {
  boogie::env::EnvConfig config = preset().env;
  config.walk.plant.physics = state.range(0) == 0 ? boogie::plant::Physics::kOde : boogie::plant::Physics::kMujoco;
  boogie::env::Env env(config);
  env.reset(static_cast<std::uint64_t>(1 + state.thread_index()));
  const std::vector<double> action(env.action_size(), 0.0);
  for (auto _ : state) {
    if (env.step(action).done) env.reset(static_cast<std::uint64_t>(1 + state.thread_index()));
  }
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

/// One gradient step of the default agent on a batch drawn from a filled replay buffer.
void BM_AgentUpdate(benchmark::State& state) {
  const boogie::env::Env env(preset().env);
  const std::size_t obs = env.observation_size();
  const std::size_t act = env.action_size();
  const boogie::train::AgentConfig& config = preset().agent;
  boogie::train::Agent agent(obs, act, config, 1);
  boogie::train::ReplayBuffer buffer(obs, act, 10000);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> o(obs), a(act), o2(obs);
  for (int i = 0; i < 10000; ++i) {
    for (double& x : o) x = u(rng);
    for (double& x : a) x = u(rng);
    for (double& x : o2) x = u(rng);
    buffer.add(o, a, u(rng), o2, false);
  }
  boogie::train::ReplayBuffer::Batch batch;
  for (auto _ : state) {
    buffer.sample(static_cast<std::size_t>(config.batch), rng, batch);
    agent.update(batch);
  }
  state.counters["updates_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_EnvStep)->Arg(0)->Arg(1)->ArgName("mujoco")->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_AgentUpdate)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
