#!/usr/bin/env bash
# The documented benchmark command, as a smoke run: `tools/scripts/benchmarks.sh --quick` (one
# repetition of everything) into a temporary table, which must have every row, each with a
# measured figure. So that a missing tool (a fresh machine without GNU time once stopped it at
# once) or a benchmark that no longer runs cannot go unseen.
# Usage: benchmarks_smoke.sh ROOT EXPECTED_ROWS
set -euo pipefail
root=$1 expected_rows=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if ! bash "$root/tools/scripts/benchmarks.sh" --quick --out "$work/BENCHMARKS.md" >"$work/log" 2>&1; then
  tail -n 20 "$work/log" >&2
  echo "benchmarks: tools/scripts/benchmarks.sh --quick failed" >&2
  exit 1
fi
rows=$(grep -c '^| ' "$work/BENCHMARKS.md" || true)
rows=$((rows - 2))  # the header and its rule
if (( rows != expected_rows )); then
  cat "$work/BENCHMARKS.md" >&2
  echo "benchmarks: $rows rows in the table, $expected_rows expected" >&2
  exit 1
fi
# Every row's measured cell (the second) holds a number, and no cell says nan or inf.
bad=$(awk -F'|' 'NR > 2 && /^\| / && ($3 !~ /[0-9]/ || tolower($0) ~ /(^|[^a-z])(nan|inf)([^a-z]|$)/)' <(grep '^| ' "$work/BENCHMARKS.md"))
if [[ -n $bad ]]; then
  echo "benchmarks: rows without a figure: $bad" >&2
  exit 1
fi
echo "[figure] benchmarks.sh --quick: $rows rows, every one measured"
