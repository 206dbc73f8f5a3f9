#!/usr/bin/env bash
# Boogie's main job, for now: build, then integrate the CPG of a tripod gait and plot it
# (out/tripod.csv, out/tripod.png). Later issues turn this into the walking simulation.
set -euo pipefail
cd "$(dirname "$0")/../.."
cmake --preset release >/dev/null
cmake --build --preset release --target boogie
mkdir -p out
build/release/tools/boogie/boogie cpg --gait tripod --duration 10 --csv out/tripod.csv --plot out/tripod.png
