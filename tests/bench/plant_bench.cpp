// Real-time factor of the plant alone and of walking (plant + core), one thread, at 1 ms steps.
// The counter `rtf` is simulated seconds per wall second.
#include <benchmark/benchmark.h>

#include "boogie/core/controller.hpp"
#include "boogie/plant/plant.hpp"

namespace {

using boogie::plant::JointArray;

JointArray standing_targets(const boogie::core::Controller<double>& c) {
  JointArray q{};
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = c.output().q_ref_rad[i];
  return q;
}

/// The plant alone, walking torques replayed from the core would need the core: so the plant is
/// stepped with the torques of a PD holding the initial pose (the same contacts and joints).
void BM_PlantStep(benchmark::State& state) {
  boogie::core::Controller<double> controller(boogie::core::ControllerConfig{}, boogie::core::Gait::kTripod);
  boogie::plant::PlantConfig config;
  config.stepper = state.range(0) == 0 ? boogie::plant::Stepper::kWorldStep : boogie::plant::Stepper::kQuickStep;
  boogie::plant::Plant plant(config);
  const JointArray q0 = standing_targets(controller);
  plant.reset(q0);
  JointArray tau{};
  for (auto _ : state) {
    const auto& s = plant.state();
    for (std::size_t i = 0; i < tau.size(); ++i) tau[i] = 5.0 * (q0[i] - s.q_rad[i]) - 3.0 * s.qd_rad_s[i];
    plant.step(tau);
  }
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * config.step_s, benchmark::Counter::kIsRate);
}

/// One control tick of `boogie walk`: core tick + one plant step, tripod.
void BM_WalkTick(benchmark::State& state) {
  boogie::core::Controller<double> controller(boogie::core::ControllerConfig{}, boogie::core::Gait::kTripod);
  boogie::plant::Plant plant(boogie::plant::PlantConfig{});
  plant.reset(standing_targets(controller));
  boogie::core::JointSensors<double> sensors;
  const boogie::core::CpgInput<double> input{1.0, {4.712, 4.712, 4.712, 4.712, 4.712, 4.712}};
  for (auto _ : state) {
    sensors.q_rad = plant.state().q_rad;
    sensors.qd_rad_s = plant.state().qd_rad_s;
    plant.step(controller.tick(sensors, input).tau_Nm);
  }
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * 0.001, benchmark::Counter::kIsRate);
}

/// The same standing robot in the second engine (PlantConfig::physics): side by side with
/// BM_PlantStep/quickstep:0 in one run, their ratio is the figure of docs/BENCHMARKS.md.
void BM_PlantStepMujoco(benchmark::State& state) {
  boogie::core::Controller<double> controller(boogie::core::ControllerConfig{}, boogie::core::Gait::kTripod);
  boogie::plant::PlantConfig config;
  config.physics = boogie::plant::Physics::kMujoco;
  boogie::plant::Plant plant(config);
  const JointArray q0 = standing_targets(controller);
  plant.reset(q0);
  JointArray tau{};
  for (auto _ : state) {
    const auto& s = plant.state();
    for (std::size_t i = 0; i < tau.size(); ++i) tau[i] = 5.0 * (q0[i] - s.q_rad[i]) - 3.0 * s.qd_rad_s[i];
    plant.step(tau);
  }
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * config.step_s, benchmark::Counter::kIsRate);
}

BENCHMARK(BM_PlantStep)->Arg(0)->Arg(1)->ArgName("quickstep");
BENCHMARK(BM_PlantStepMujoco);
BENCHMARK(BM_WalkTick);

}  // namespace

BENCHMARK_MAIN();
