// The bus path's figures, a walk per iteration: the real-time mode's command latency on the
// virtual bus (counters in µs, and the share of ticks whose commands came after the next tick
// began), and how fast the lock-step bus path runs (`rtf`, simulated seconds per wall second).
// Run with --benchmark_repetitions=5 for medians; each iteration takes the walk's duration.
#include <benchmark/benchmark.h>

#include "boogie/walk/walk.hpp"

namespace {

using boogie::walk::WalkSpec;

WalkSpec bus_walk(double duration_s, bool real_time) {
  WalkSpec spec;
  spec.duration_s = duration_s;
  spec.bus.can_url.clear();  // a virtual bus served here, the firmware in its thread
  spec.bus.real_time = real_time;
  return spec;
}

/// A tripod walk over the three default FD buses in real time; arg: its duration [ms].
void BM_RealTimeLatency(benchmark::State& state) {
  const WalkSpec spec = bus_walk(static_cast<double>(state.range(0)) * 1e-3, true);
  double p50 = 0, p99 = 0, max = 0, late = 0, overrun = 0;
  for (auto _ : state) {
    const boogie::walk::WalkResult w = boogie::walk::run_walk(spec);
    const boogie::walk::BusReport& r = *w.summary.bus;
    p50 = r.latency_p50_s.value_or(0) * 1e6;
    p99 = r.latency_p99_s.value_or(0) * 1e6;
    max = r.latency_max_s.value_or(0) * 1e6;
    late = 100.0 * r.deadline_misses / (spec.duration_s * spec.control.rate_hz);
    overrun = 100.0 * r.plant_overruns / (spec.duration_s * spec.control.rate_hz);
  }
  state.counters["p50_us"] = p50;
  state.counters["p99_us"] = p99;
  state.counters["max_us"] = max;
  state.counters["late_pct"] = late;
  state.counters["plant_overrun_pct"] = overrun;
}

/// The same walk lock-stepped, as fast as the machine allows: over the virtual bus (the firmware
/// in its thread, the bus's server in another) and over the in-process bus (one thread).
void lock_step_walk(benchmark::State& state, const WalkSpec& spec) {
  for (auto _ : state) benchmark::DoNotOptimize(boogie::walk::run_walk(spec).summary.distance_m);
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * spec.duration_s, benchmark::Counter::kIsRate);
}
void BM_LockStepBusWalk(benchmark::State& state) { lock_step_walk(state, bus_walk(static_cast<double>(state.range(0)) * 1e-3, false)); }
/// The default path: the in-process bus, one thread; arg 2: the engine (0 ODE, 1 MuJoCo), side by
/// side in one run (issue 23's speed figure).
void BM_LockStepLocalBusWalk(benchmark::State& state) {
  WalkSpec spec = bus_walk(static_cast<double>(state.range(0)) * 1e-3, false);
  spec.bus.can_url = boogie::walk::kLocalBusUrl;
  spec.plant.physics = state.range(1) == 0 ? boogie::plant::Physics::kOde : boogie::plant::Physics::kMujoco;
  lock_step_walk(state, spec);
}


BENCHMARK(BM_RealTimeLatency)->Arg(3000)->ArgName("ms")->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_LockStepBusWalk)->Arg(3000)->ArgName("ms")->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_LockStepLocalBusWalk)
    ->Args({3000, 0})
    ->Args({3000, 1})
    ->ArgNames({"ms", "mujoco"})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
