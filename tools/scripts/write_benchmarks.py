#!/usr/bin/python3
"""Writes docs/BENCHMARKS.md from the outputs tools/scripts/benchmarks.sh gathered in WORK_DIR.
Every figure stands next to its anchor, measured in the same run, and their ratio.
Usage: write_benchmarks.py WORK_DIR REPETITIONS OUT.md"""
import datetime
import json
import os
import platform
import re
import sys


def gbench(work: str, name: str) -> dict:
    """name -> {counter or 'real_time_ns': value} of a Google Benchmark JSON (the median when repeated)."""
    with open(os.path.join(work, f"{name}.json")) as f:
        data = json.load(f)
    out = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name", "median") != "median":
            continue
        parts = b.get("run_name", b["name"]).split("/")
        key = "/".join(p for p in parts if p != "real_time" and not p.startswith("iterations:"))
        scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
        out[key] = {**{k: v for k, v in b.items() if isinstance(v, (int, float))}, "real_time_ns": b["real_time"] * scale}
    return out


def main() -> int:
    work, reps, out_path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    plant = gbench(work, "plant_bench")
    bus = gbench(work, "bus_bench")
    train = gbench(work, "train_bench")
    with open(os.path.join(work, "hyperfine.json")) as f:
        hyper = {r["command"]: r for r in json.load(f)["results"]}
    ticks = dict(re.findall(r"^(\w+): (\d+) instructions per tick", open(os.path.join(work, "tick_instructions.txt")).read(), re.M))
    mcu = open(os.path.join(work, "mcu.txt")).read()
    memory = dict(line.split() for line in open(os.path.join(work, "memory.txt")) if line.strip())

    rows = []

    def row(figure, measured, anchor, ratio):
        rows.append(f"| {figure} | {measured} | {anchor} | {ratio} |")

    def us(b):
        return f"{b['real_time_ns'] / 1e3:.1f} µs"

    ode, quick, mj, walk_tick = plant["BM_PlantStep/quickstep:0"], plant["BM_PlantStep/quickstep:1"], plant["BM_PlantStepMujoco"], plant["BM_WalkTick"]
    row("plant step, standing, `dWorldStep` (`plant_bench`)", f"{us(ode)} ({ode['rtf']:.1f}× real time)",
        f"the MuJoCo plant (`--physics mujoco`): {us(mj)} ({mj['rtf']:.1f}×)", f"MuJoCo {ode['real_time_ns'] / mj['real_time_ns']:.1f}× faster")
    row("plant step, standing, `dWorldQuickStep` (50 iterations; does not walk)", f"{us(quick)} ({quick['rtf']:.1f}×)", f"`dWorldStep`: {us(ode)}",
        f"{ode['real_time_ns'] / quick['real_time_ns']:.2f}×")
    row("plant real-time factor walking (plant + core, `BM_WalkTick`)", f"{walk_tick['rtf']:.1f}× ({us(walk_tick)} a tick)", "real time: 1 ms a tick",
        f"{walk_tick['rtf']:.1f}×")
    local = bus["BM_LockStepLocalBusWalk/ms:3000/mujoco:0"]["rtf"]
    row("SIL real-time factor, lock-step 3 s tripod, local bus (the default; one thread: `bus_bench`)", f"{local:.2f}×",
        "real time: 1×", f"{local:.2f}×")
    local_mj = bus["BM_LockStepLocalBusWalk/ms:3000/mujoco:1"]["rtf"]
    row("SIL real-time factor, the same walk in the MuJoCo plant (`--physics mujoco`; issue 23's target: 20×)", f"{local_mj:.2f}×",
        f"ODE: {local:.2f}×", f"{local_mj / local:.2f}")
    virtual = bus["BM_LockStepBusWalk/ms:3000"]["rtf"]
    row("SIL real-time factor, lock-step 3 s tripod, virtual bus (`--can virtual:NAME`, three threads)", f"{virtual:.2f}×",
        f"local bus: {local:.2f}×", f"{virtual / local:.2f}")
    a, b = hyper["virtual"], hyper["local"]
    row(f"`boogie walk --duration 5`, whole command, virtual bus against the default local bus (hyperfine, mean of {len(a['times'])})",
        f"{a['mean']:.2f} s", f"`boogie walk`: {b['mean']:.2f} s", f"{a['mean'] / b['mean']:.2f}")
    a = hyper["two-process"]
    row(f"`boogie fw` + `boogie sim` over a virtual bus, two processes, 5 s lock-step (hyperfine, mean of {len(a['times'])})",
        f"{a['mean']:.2f} s", f"`boogie walk`: {b['mean']:.2f} s", f"{a['mean'] / b['mean']:.2f}")
    rt = bus["BM_RealTimeLatency/ms:3000"]
    row("command→feedback latency, real time over the virtual bus, p50 / p99 / max (`bus_bench`)",
        f"{rt['p50_us']:.0f} / {rt['p99_us']:.0f} / {rt['max_us']:.0f} µs; {rt['late_pct']:.1f} % of ticks late", "the tick: 1000 µs",
        f"p99 {rt['p99_us'] / 1000:.2f} of a tick")
    one, two = train["BM_EnvStep/mujoco:0/threads:1"], train["BM_EnvStep/mujoco:0/threads:2"]
    one_mj, two_mj = train["BM_EnvStep/mujoco:1/threads:1"], train["BM_EnvStep/mujoco:1/threads:2"]
    row("environment steps/s, one environment (`train_bench`)", f"{one['steps_per_s']:.0f}", "real time: 20 steps/s (one 0.05 s step)",
        f"{one['steps_per_s'] / 20:.1f}×")
    row("environment steps/s, two threads, one environment each", f"{two['steps_per_s']:.0f}", f"one thread: {one['steps_per_s']:.0f}",
        f"{two['steps_per_s'] / one['steps_per_s']:.2f}× (2 cores)")
    row("environment steps/s in the MuJoCo plant, one environment (`train --physics mujoco`; issue 23's target: 4× ODE's)",
        f"{one_mj['steps_per_s']:.0f}", f"ODE: {one['steps_per_s']:.0f}", f"{one_mj['steps_per_s'] / one['steps_per_s']:.2f}×")
    row("environment steps/s in the MuJoCo plant, two threads", f"{two_mj['steps_per_s']:.0f}", f"ODE: {two['steps_per_s']:.0f}",
        f"{two_mj['steps_per_s'] / two['steps_per_s']:.2f}×")
    upd = train["BM_AgentUpdate"]
    row("training updates/s (TD3, default preset's networks and batch)", f"{upd['updates_per_s']:.0f}",
        f"environment steps/s: {one['steps_per_s']:.0f} (one update per step)", f"{upd['updates_per_s'] / one['steps_per_s']:.2f}")
    if "float" in ticks and "fixed" in ticks:
        row("firmware controller tick on the host, instructions (callgrind)", f"fixed point: {int(ticks['fixed']):,}", f"float: {int(ticks['float']):,}",
            f"{int(ticks['fixed']) / int(ticks['float']):.2f}")
    for board, core in (("mps2-an386", "Cortex-M4F"), ("mps2-an500", "Cortex-M7")):
        m = re.search(board + r": a recorded 10 s SIL run .*instructions-per-tick (\d+) max (\d+) control (\d+) max (\d+)", mcu)
        p = re.search(board + r", policy: policy-inference (\d+)", mcu)
        if m:
            tick, tick_max, control, control_max = (int(g) for g in m.groups())
            row(f"MCU control instructions per tick, {core} (QEMU -icount, the recorded 10 s SIL run: node, supervisor, CPG, PD)",
                f"mean {control:,}, worst {control_max:,}", "the control tick's budget: 10,000", f"worst {control_max / 10000:.2f}")
            row(f"MCU instructions per tick with the policy's slice, {core} (the budget is the control tick's; the slice comes on top)",
                f"mean {tick:,}, worst {tick_max:,}", "the control tick's budget: 10,000", f"worst {tick_max / 10000:.2f}")
        if p:
            row(f"MCU instructions per policy inference, {core} (spread over 16 ticks)", f"{int(p.group(1)):,}",
                "the control tick's budget: 10,000", f"{int(p.group(1)) / 10000:.2f}")
    rates = {}
    for line in open(os.path.join(work, "mpi.txt")):
        name, value = line.split()
        rates.setdefault(name, []).append(float(value))
    median = {name: sorted(v)[len(v) // 2] for name, v in rates.items()}
    if "threads-2" in median:
        for n, workers in ((1, "the learner and one worker thread"), (2, "one worker rank"), (3, "two worker ranks")):
            name = f"ranks-{n}"
            if name in median:
                row(f"training across MPI ranks, `mpirun -np {n} boogie train`, {workers}: environment steps/s (12 episodes, median of {len(rates[name])})",
                    f"{median[name]:.0f}", f"`boogie train --threads 2`: {median['threads-2']:.0f}", f"{median[name] / median['threads-2']:.2f}")
    anchor = int(memory.get("walk-local", "0"))
    for name, kib in memory.items():
        row(f"peak memory, `{name}` (GNU time)", f"{int(kib) / 1024:.1f} MiB", f"`walk-local`: {anchor / 1024:.1f} MiB", f"{int(kib) / max(anchor, 1):.2f}")

    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    text = f"""# Benchmarks

Generated by `tools/scripts/benchmarks.sh` on {stamp} ({platform.machine()}, {os.cpu_count()} cores; Google Benchmark
medians of {reps}, hyperfine means of {reps}). Do not edit: run the script again. Each figure is measured side by side with
its anchor in the same run; the ratio is figure over anchor unless it says otherwise. The timings of this machine spread
by about ±15 % between runs minutes apart (a shared VM without hardware counters): compare ratios, not absolute times.
How the figures came about and what they mean: docs/MEASUREMENTS.md, "Performance".

| figure | measured | anchor (same run) | ratio |
| --- | --- | --- | --- |
""" + "\n".join(rows) + "\n"
    tmp = out_path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, out_path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
