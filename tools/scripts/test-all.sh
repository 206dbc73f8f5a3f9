#!/usr/bin/env bash
# Builds and runs Boogie's whole test suite (run tools/scripts/install-deps.sh first):
#   1. the portable core cross-compiled for Cortex-M4F, linked under the heap guard;
#   2. every test under ASan + UBSan (debug-asan preset);
#   3. every test in the release build, which also smoke-runs the benchmarks.
# Exits non-zero at the first failure.
set -euo pipefail
cd "$(dirname "$0")/../.."

echo "== cross build of the portable core (arm-none-eabi, Cortex-M4F) with the heap link guard"
cmake --preset cross-m4 >/dev/null
cmake --build --preset cross-m4

echo "== tests under ASan + UBSan"
cmake --preset debug-asan >/dev/null
cmake --build --preset debug-asan
ctest --preset debug-asan

echo "== tests, release build"
cmake --preset release >/dev/null
cmake --build --preset release
ctest --preset release
