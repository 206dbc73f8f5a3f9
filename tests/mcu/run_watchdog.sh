#!/usr/bin/env bash
# The firmware image's watchdog resets a hung loop: the image's test build that hangs at its
# 100th tick (boogie_firmware_hang.elf) runs in QEMU with -no-reboot, so that the board's reset
# ends QEMU. Passes when the loop ran, hung, the watchdog's NMI came and the reset ended the run
# (QEMU's own exit, not the image's: a run that ends any other way, or not within the timeout,
# fails). The stimulus is a few ticks of a SIL run's frames, made here.
# Usage: run_watchdog.sh MACHINE IMAGE
set -euo pipefail
machine=$1 image=$2
if [[ ! -f $image ]]; then
  echo "mcu: no image $image (build the cross presets first: tools/scripts/test-all.sh does)" >&2
  exit 1
fi
case $machine in
  mps2-an386) addr=0x21000000 ;;
  mps2-an500) addr=0x60000000 ;;
  *) echo "mcu: no PSRAM address for $machine" >&2; exit 1 ;;
esac
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# 1,000 bus ticks of a SYNC and one joint's feedback (their CRCs are not made: the node rejects
# them, and the loop ticks on all the same): enough for the loop to reach its hang.
/usr/bin/python3 - "$work/stimulus.bin" <<'PY'
import struct, sys
record = lambda can_id, data: struct.pack("<HBB8sI", can_id, 0, len(data), data.ljust(8, b"\0"), 0)
ticks = 1000
records = b"".join(record(0x010, struct.pack("<BBI", 0, 0, k)) + record(0x200, bytes(8)) for k in range(ticks))
open(sys.argv[1], "wb").write(b"BGSTIM01" + struct.pack("<II", 2 * ticks, 0) + records)
PY
set +e
got=$(timeout 60 qemu-system-arm -machine "$machine" -display none -chardev stdio,id=semihost \
  -semihosting-config enable=on,target=native,chardev=semihost -icount shift=0,sleep=off -no-reboot \
  -device loader,file="$work/stimulus.bin",addr=$addr -kernel "$image" </dev/null | tr -d '\r')
status=$?
set -e
echo "$machine: $got (QEMU exit status $status)"
expected=$'boogie-app: start\nboogie-app: hanging (test build)\nboogie-app: watchdog: the loop missed its feeds; reset'
if [[ $status != 0 || "$got" != "$expected" ]]; then
  echo "mcu: the hung loop was not reset by the watchdog (status $status; 124 is the timeout)" >&2
  exit 1
fi
echo "[figure] $machine: the firmware image's loop hung at tick 100; the watchdog's NMI, then its reset, ended the run"
