#!/usr/bin/env bash
# Regenerates docs/BENCHMARKS.md: runs every benchmark of the repo on this machine, each figure
# side by side with its anchor in the same run, and writes the table (tools/scripts/write_benchmarks.py).
#   tools/scripts/benchmarks.sh [--quick] [--out FILE]
# --quick: one repetition each (a smoke run of the generator, a few minutes); by default five
# repetitions of the Google Benchmark figures (medians) and five hyperfine runs (about six
# minutes on 2 cores). --out: where the table goes (default docs/BENCHMARKS.md); the test suite's
# smoke run (Benchmarks.QuickRunWritesEveryRow) writes to a temporary file.
# What it runs: Google Benchmark (plant_bench, bus_bench, train_bench: time), callgrind (the host
# tick's instructions, tick-instructions.sh), QEMU -icount (the MCU figures of the `mcu` tests),
# hyperfine (whole `boogie walk` commands over each bus path), training under mpirun with 1, 2
# and 3 ranks, and GNU time (peak memory).
set -euo pipefail
cd "$(dirname "$0")/../.."

reps=5
out=docs/BENCHMARKS.md
while [ $# -gt 0 ]; do
  case $1 in
    --quick) reps=1 ;;
    --out) out=${2:?benchmarks: --out needs a file}; shift ;;
    *) echo "benchmarks: unknown option '$1' (--quick, --out FILE)" >&2; exit 2 ;;
  esac
  shift
done
for tool in hyperfine valgrind /usr/bin/time; do
  command -v "$tool" >/dev/null || { echo "benchmarks: $tool not found (tools/scripts/install-deps.sh)" >&2; exit 1; }
done

cmake --preset release >/dev/null
cmake --build --preset release
bench=build/release/tests/bench
boogie=build/release/tools/boogie/boogie
work=$(mktemp -d /tmp/boogie-bench.XXXXXX)
trap 'rm -rf "$work"' EXIT

gbench() {  # gbench NAME [flags...]: a Google Benchmark binary's JSON, medians of $reps
  local name=$1
  shift
  echo "benchmarks: $name" >&2
  "$bench/$name" --benchmark_format=json --benchmark_repetitions="$reps" --benchmark_report_aggregates_only="$([ "$reps" -gt 1 ] && echo true || echo false)" "$@" >"$work/$name.json"
}
gbench plant_bench --benchmark_min_time=1
gbench bus_bench
gbench train_bench --benchmark_min_time=2

echo "benchmarks: callgrind (host tick instructions)" >&2
tools/scripts/tick-instructions.sh build/release >"$work/tick_instructions.txt"

echo "benchmarks: the MCU under QEMU -icount" >&2
ctest --test-dir build/release -L mcu -V 2>&1 | grep '\[figure\]' >"$work/mcu.txt" || true

echo "benchmarks: hyperfine (whole walks over each bus path)" >&2
walk="$boogie walk --duration 5 --policy none --no-plots --out $work/walk"
# The two-process run: the firmware (boogie fw) and the simulator (boogie sim) over a virtual bus.
two="$boogie fw --can virtual:bench2-\$\$ --policy none --json >/dev/null & $boogie sim --can virtual:bench2-\$\$ --duration 5 --policy none --no-plots --out $work/two; wait"
hyperfine --runs "$reps" --warmup 1 --export-json "$work/hyperfine.json" -n local "$walk" -n virtual "$walk --can virtual:bench-$$" \
  -n two-process "bash -c '$two'" >/dev/null

echo "benchmarks: training across MPI ranks (1, 2, 3; and two threads)" >&2
# The training loop's own rate (the "budget done" line's steps/s: without start-up, the final
# noise-free episode and the plots), median of $reps runs of 12 episodes each. mpirun runs in a
# private network namespace: Open MPI's runtime would open sockets on the machine's interfaces.
as_root=$([ "$(id -u)" -eq 0 ] && echo --allow-run-as-root || true)
train_rate() {  # train_rate NAME COMMAND...: one "NAME STEPS_PER_S" line per run
  local name=$1
  shift
  for _ in $(seq "$reps"); do
    rm -rf "$work/mpi"
    "$@" --episodes 12 --seed 1 --out "$work/mpi" 2>/dev/null | sed -n "s/^budget done after .* environment steps, \([0-9]*\) steps\/s.*/$name \1/p" >>"$work/mpi.txt"
  done
}
mpirun_np() {  # mpirun_np N ARGS...: boogie under mpirun, N ranks, in a private network
  local n=$1
  shift
  # --bind-to none: mpirun binds each of up to two ranks to one core, which would put the one
  # rank's learner and worker thread on a single core (measured: 115 steps/s instead of 163).
  unshare -n sh -c "ip link set lo up && exec mpirun --enable-recovery --oversubscribe --bind-to none $as_root --mca btl self,vader -np $n $boogie $*"
}
train_rate threads-2 "$boogie" train --threads 2
train_rate ranks-1 mpirun_np 1 train --threads 1
train_rate ranks-2 mpirun_np 2 train
train_rate ranks-3 mpirun_np 3 train

echo "benchmarks: peak memory (GNU time)" >&2
mem() {  # mem NAME COMMAND...: the peak resident set [KiB] of one run
  local name=$1
  shift
  /usr/bin/time -f "$name %M" -o "$work/mem-$name.txt" "$@" >/dev/null 2>&1
  cat "$work/mem-$name.txt" >>"$work/memory.txt"
}
mem "walk-local" $walk --can local
mem "walk-virtual" $walk --can virtual:bench-mem-$$
mem "train-2-workers" "$boogie" train --episodes 4 --threads 2 --out "$work/train"
mem "eval" "$boogie" eval --policy policies/default.bqn --episodes 1

/usr/bin/python3 tools/scripts/write_benchmarks.py "$work" "$reps" "$out"
echo "benchmarks: wrote $out" >&2
