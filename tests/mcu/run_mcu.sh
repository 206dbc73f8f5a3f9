#!/usr/bin/env bash
# Runs the tick sequence on the host and in QEMU (machine $2, image $3, -icount shift=0 so that
# instructions are counted, semihosting for output and exit status) and compares the hashes.
# Usage: run_mcu.sh HOST_EXE MACHINE IMAGE
set -euo pipefail
host=$1 machine=$2 image=$3
if [[ ! -f $image ]]; then
  echo "mcu: no image $image (build the cross presets first: tools/scripts/test-all.sh does)" >&2
  exit 1
fi
expected=$("$host")
# Semihosting's console on stdout (by default QEMU writes it to stderr).
if ! got=$(timeout 240 qemu-system-arm -machine "$machine" -display none -chardev stdio,id=semihost \
  -semihosting-config enable=on,target=native,chardev=semihost -icount shift=0 -kernel "$image" </dev/null | tr -d '\r'); then
  echo "mcu: QEMU failed on $image (exit status: the image's, or QEMU's own)" >&2
  exit 1
fi
echo "host: $expected"
echo "$machine: $got"
first=$(head -n 1 <<<"$got")
if [[ "${first%% instructions-per-tick*}" != "$expected" ]]; then echo "mcu: the MCU's hashes differ from the host's" >&2; exit 1; fi
per_tick=${first##* instructions-per-tick }
stack=${first##* stack-bytes }
if (( stack > 4096 )); then echo "mcu: the stack reached $stack B, beyond its 4 KiB" >&2; exit 1; fi
echo "[figure] $machine: ${per_tick%% *} instructions per tick (firmware node + policy slice + float controller + fixed-point controller), hashes equal to the host's; stack high-water mark ${first##* stack-bytes } B (painted; budget 4096)"
echo "[figure] $machine, instructions per call: $(sed -n 2p <<<"$got")"
policy=$(sed -n 3p <<<"$got")
# The inference kernel's budget: at most 1.5 instructions per multiply-accumulate.
per_mac_x1000=${policy##* instructions-per-mac-x1000 }
if [[ ! $per_mac_x1000 =~ ^[0-9]+$ ]] || (( per_mac_x1000 > 1500 )); then
  echo "mcu: the policy's inference took ${per_mac_x1000}/1000 instructions per MAC, over its budget of 1.5: $policy" >&2
  exit 1
fi
echo "[figure] $machine, policy: $policy (budget 1500 per 1000 MACs)"
echo "[figure] $machine, parts: $(sed -n 4p <<<"$got")"
read -r text data bss _ < <(arm-none-eabi-size "$image" | tail -n 1)
echo "[figure] $machine image: flash $((text + data)) B (text $text, data $data), RAM $((data + bss)) B static + the 4 KiB stack (budget 128 KiB flash, 32 KiB RAM)"
