// One controller tick (CPG step, joint map, 18 PD), float and fixed, on the host.
#include <benchmark/benchmark.h>

#include "boogie/core/controller.hpp"

namespace {

template <class T>
void BM_ControllerTick(benchmark::State& state) {
  boogie::core::Controller<T> controller(boogie::core::ControllerConfig{}, boogie::core::Gait::kTripod);
  boogie::core::JointSensors<T> sensors{};
  const boogie::core::CpgInput<T> input{};
  for (auto _ : state) {
    const auto& out = controller.tick(sensors, input);
    benchmark::DoNotOptimize(out.tau_Nm.data());
    sensors.q_rad = out.q_ref_rad;
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_ControllerTick<float>)->Name("ControllerTick/float");
BENCHMARK(BM_ControllerTick<boogie::Q7_24>)->Name("ControllerTick/fixed_Q7.24");

}  // namespace

BENCHMARK_MAIN();
