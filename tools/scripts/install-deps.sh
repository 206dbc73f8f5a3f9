#!/usr/bin/env bash
# Installs every build, test and tool dependency of Boogie from Debian 12 packages.
# Idempotent and non-interactive: packages already present are skipped by apt-get, and
# `apt-get update` runs only when a wanted package is missing.
# Runs apt-get directly as root, or through sudo otherwise.
set -euo pipefail

packages=(
  # build
  build-essential cmake ninja-build pkg-config
  # libraries
  libeigen3-dev libode-dev liblcm-dev liblcm-bin libglib2.0-dev libcli11-dev nlohmann-json3-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev valgrind
  # the portable core's cross build (Cortex-M)
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib
  # plots
  gnuplot-nox fonts-dejavu-core
  # CAN: python-can reads the candump logs in a test; can-utils (candump) for people and the VM
  python3-can can-utils
)

if [ "$(id -u)" -eq 0 ]; then as_root=(); else as_root=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
