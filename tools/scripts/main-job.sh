#!/usr/bin/env bash
# Boogie's main job: build, then walk the simulated robot for 10 s in a tripod gait (the firmware
# driving the ODE plant over CAN, the shipped trained policy setting the CPG's amplitude and lags)
# and write the results and its figures to out/walk/.
set -euo pipefail
cd "$(dirname "$0")/../.."
cmake --preset release >/dev/null
cmake --build --preset release --target boogie
build/release/tools/boogie/boogie walk --gait tripod --duration 10 --out out/walk
build/release/tools/boogie/boogie plot out/walk
echo "Outputs: out/walk/summary.json (metrics), out/walk/trace.csv (every tick),"
echo "         out/walk/telemetry.lcmlog (LCM telemetry), out/walk/index.html (the figures, PNG and SVG),"
echo "         out/walk/can0.log .. can2.log (every CAN frame, candump format)"
