#!/usr/bin/env bash
# Runs the libFuzzer targets of every decoder (tests/fuzz, the `fuzz` preset: clang-14 with ASan
# and UBSan), one target at a time, each on a temporary copy of its seed corpus (tests/fuzz/corpus
# is never written to):
#   fuzz.sh smoke        CI: every target bounded and deterministic (-seed=1, -runs=its smoke count)
#   fuzz.sh long [RUNS [TARGET...]]  every target (or the TARGETs: fuzz_can_frame ...) RUNS
#                        executions (default 10,000,000)
# Prints per target: executions, cov (edges), ft (features), corpus size, crashes, seconds.
# Exits non-zero on any finding: a crash, sanitizer report, leak, timeout (10 s) or out-of-memory.
# FUZZ_JOBS=N limits the build's parallel jobs.
set -euo pipefail
cd "$(dirname "$0")/../.."

mode=${1:-smoke}
case "$mode" in
  smoke) ;;
  long) long_runs=${2:-10000000}; shift $(($# > 1 ? 2 : 1)) ;;
  *) echo "usage: fuzz.sh smoke | long [RUNS [TARGET...]]" >&2; exit 2 ;;
esac
[ "$mode" = long ] && [ $# -gt 0 ] && targets=("$@") || targets=()
if [ ${#targets[@]} -eq 0 ]; then
  for src in tests/fuzz/fuzz_*.cpp; do targets+=("$(basename "$src" .cpp)"); done
fi

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz ${FUZZ_JOBS:+-j "$FUZZ_JOBS"}

# Smoke executions per target: about 40 s for all of them together on a 2-core machine under load.
declare -A smoke_runs=(
  [fuzz_can_frame]=100000 [fuzz_can_dbc]=200000 [fuzz_topology]=8000 [fuzz_policy_blob]=30000
  [fuzz_policy_file]=30000 [fuzz_checkpoint]=5000 [fuzz_candump]=50000 [fuzz_lcm_log]=3000
)

bin=build/fuzz/tests/fuzz
work=$(mktemp -d /tmp/boogie-fuzz.XXXXXX)
trap 'rm -rf "$work"' EXIT

failed=0
printf '%-18s %12s %7s %7s %14s %8s %9s\n' target executions cov ft corpus crashes seconds
for t in "${targets[@]}"; do
  runs=${long_runs:-${smoke_runs[$t]:?no smoke count for $t in fuzz.sh}}
  corpus="$work/$t"
  cp -r "tests/fuzz/corpus/${t#fuzz_}" "$corpus"
  flags=(-seed=1 -runs="$runs" -timeout=10 -print_final_stats=1 -artifact_prefix="$work/$t-")
  # Per-target libFuzzer flags (-max_len, ...) and dictionary, when the target has them.
  if [ -f "tests/fuzz/$t.options" ]; then read -r -a extra < "tests/fuzz/$t.options"; flags+=("${extra[@]}"); fi
  if [ -f "tests/fuzz/$t.dict" ]; then flags+=(-dict="tests/fuzz/$t.dict"); fi
  start_ns=$(date +%s%N)
  status=0
  "$bin/$t" "${flags[@]}" "$corpus" >"$work/$t.log" 2>&1 || status=$?
  seconds=$(awk -v a="$start_ns" -v b="$(date +%s%N)" 'BEGIN { printf "%.1f", (b - a) / 1e9 }')
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$t.log")
  last=$(grep -E '^#[0-9]+' "$work/$t.log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p' <<<"$last")
  crashes=$(find "$work" -maxdepth 1 -name "$t-*" | wc -l)
  printf '%-18s %12s %7s %7s %14s %8s %9s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$crashes" "$seconds"
  if [ "$status" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    failed=1
    echo "fuzz.sh: $t found something (exit $status); its output:" >&2
    tail -n 60 "$work/$t.log" >&2
    mkdir -p build/fuzz/findings && cp "$work/$t-"* build/fuzz/findings/ 2>/dev/null || true
    echo "fuzz.sh: the inputs are in build/fuzz/findings/; replay one with $bin/$t FILE" >&2
  fi
done
exit "$failed"
