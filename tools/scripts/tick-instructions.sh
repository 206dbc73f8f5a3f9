#!/usr/bin/env bash
# Instructions per controller tick on the host, counted by callgrind (repeatable, unlike time):
# runs tick_count with 1000 and 2000 ticks and divides the difference by 1000, so set-up and
# process start-up cancel out. Usage: tools/scripts/tick-instructions.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build/release}
exe="$build/tests/bench/tick_count"
[ -x "$exe" ] || { echo "tick-instructions: $exe not found; build the release preset first" >&2; exit 1; }
command -v valgrind >/dev/null || { echo "tick-instructions: valgrind not found (tools/scripts/install-deps.sh)" >&2; exit 1; }

count() {  # count TYPE TICKS -> total instructions
  local out
  out=$(mktemp)
  valgrind --tool=callgrind --callgrind-out-file="$out" "$exe" "$1" "$2" >/dev/null 2>&1 || true
  awk '/^summary:/ {print $2}' "$out"
  rm -f "$out"
}

for type in float fixed; do
  a=$(count "$type" 1000)
  b=$(count "$type" 2000)
  echo "$type: $(( (b - a) / 1000 )) instructions per tick (callgrind, $exe)"
done
