#!/usr/bin/env bash
# Builds and runs Boogie's whole test suite (run tools/scripts/install-deps.sh first):
#   1. the portable core and the MCU images cross-compiled for Cortex-M4F and Cortex-M7, linked
#      under the heap guard (the host tests then run the images in QEMU, label mcu);
#   2. every test under ASan + UBSan (debug-asan preset);
#   3. the tests of the threaded parts under TSan (debug-tsan preset: the bus, the walk over it,
#      the fault campaign);
#   4. the libFuzzer target of every decoder, bounded and deterministic (fuzz preset, clang);
#   5. every test in the release build, which also smoke-runs the benchmarks.
# Exits non-zero at the first failure.
set -euo pipefail
cd "$(dirname "$0")/../.."

echo "== cross builds of the portable core and the MCU images (arm-none-eabi: Cortex-M4F, Cortex-M7) with the heap link guard"
for preset in cross-m4 cross-m7; do
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset"
done

echo "== tests under ASan + UBSan"
cmake --preset debug-asan >/dev/null
cmake --build --preset debug-asan
ctest --preset debug-asan

echo "== the threaded parts under ThreadSanitizer: the virtual bus's server, the firmware's thread, the fault campaign"
cmake --preset debug-tsan >/dev/null
cmake --build --preset debug-tsan
ctest --preset debug-tsan

echo "== fuzz targets of every decoder, smoke run (clang, libFuzzer with ASan + UBSan)"
bash tools/scripts/fuzz.sh smoke

echo "== tests, release build"
cmake --preset release >/dev/null
cmake --build --preset release
ctest --preset release
