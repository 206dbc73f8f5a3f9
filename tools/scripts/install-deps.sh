#!/usr/bin/env bash
# Installs every build, test and tool dependency of Boogie from Debian 12 packages.
# Idempotent and non-interactive: packages already present are skipped by apt-get, and
# `apt-get update` runs only when a wanted package is missing.
# Runs apt-get directly as root, or through sudo otherwise.
# Then the 3D replay page's npm packages (web/viewer/package-lock.json: three.js, esbuild,
# playwright-core, pngjs), as the invoking user, when web/viewer/node_modules is missing or older
# than the lock.
set -euo pipefail

packages=(
  # build
  build-essential cmake ninja-build pkg-config
  # libraries
  libeigen3-dev libode-dev liblcm-dev liblcm-bin libglib2.0-dev libcli11-dev nlohmann-json3-dev
  # the training files' CRC-32
  zlib1g-dev
  # tests and benchmarks (time: GNU time's peak memory in tools/scripts/benchmarks.sh; linux-perf:
  # the profile docs/ARCHITECTURE.md, "Performance", quotes)
  libgtest-dev libgmock-dev libbenchmark-dev valgrind hyperfine time linux-perf
  # training across processes and machines (`mpirun --enable-recovery -np N boogie train`)
  openmpi-bin libopenmpi-dev
  # the second physics engine: the plant in MuJoCo 2.2 (sim/plant/src/mujoco_engine.cpp, --physics mujoco)
  libmujoco-dev
  # the fuzz targets (tests/fuzz, tools/scripts/fuzz.sh): clang-14 and its libFuzzer runtime
  clang libclang-rt-14-dev
  # the portable core's cross build (Cortex-M), and the boards that run its images
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
  # plots
  gnuplot-nox fonts-dejavu-core
  # CAN: python-can reads the candump logs in a test; can-utils (candump) for people and the VM
  python3-can can-utils
  # the hardware-in-the-loop VM: real SocketCAN vcan under QEMU (tests/hil); unshare and ip for
  # the telemetry test's private network namespace
  qemu-system-x86 busybox-static iproute2 cpio util-linux
  # the 3D replay (`boogie view`): its HTTP server, and the browser its test drives
  libcpp-httplib-dev chromium
)
# Node.js and npm bundle the replay page and run its browser test. Debian's, unless a Node.js with
# its npm is already there (Debian's npm package would conflict with that npm).
if ! command -v npm >/dev/null 2>&1; then packages+=(nodejs npm); fi

# The VM boots Debian's own kernel, unpacked from its package (not installed): kept here.
hil_cache=/var/cache/boogie-hil

if [ "$(id -u)" -eq 0 ]; then as_root=(); else as_root=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

have_kernel() { ls "$hil_cache"/linux-image-*-amd64_*.deb >/dev/null 2>&1; }

viewer="$(cd "$(dirname "$0")/../.." && pwd)/web/viewer"
# npm writes node_modules/.package-lock.json at each install: older than the lock, or missing,
# means the packages are not the locked ones.
npm_packages() {
  if [ ! -f "$viewer/node_modules/.package-lock.json" ] || [ "$viewer/package-lock.json" -nt "$viewer/node_modules/.package-lock.json" ]; then
    echo "install-deps: npm ci in web/viewer (three.js, esbuild, playwright-core, pngjs)"
    (cd "$viewer" && npm ci --no-audit --no-fund)
  fi
}

if [ "${#missing[@]}" -eq 0 ] && have_kernel; then
  echo "install-deps: all ${#packages[@]} packages present, and the VM's kernel"
  npm_packages
  exit 0
fi

export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
if [ "${#missing[@]}" -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
if ! have_kernel; then
  # linux-image-amd64 names the current kernel package; download that one.
  kernel=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
  echo "install-deps: fetching $kernel for the VM into $hil_cache"
  "${as_root[@]}" mkdir -p "$hil_cache"
  (cd "$hil_cache" && "${as_root[@]}" apt-get download -qq "$kernel")
fi
npm_packages
