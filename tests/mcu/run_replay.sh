#!/usr/bin/env bash
# Records a SIL run (`boogie walk`: 10 s, the shipped policy in the firmware, commanded by the host
# script replay_commands.csv (a turn, a speed change, a stop: host frames and ramps), lock-step on the
# local bus, every bus logged), turns the frames the plant's nodes sent into a
# stimulus (make_stimulus.py), replays it through the firmware image's loop on the host and
# through the firmware image itself in QEMU (the stimulus loaded into the board's PSRAM, its
# SysTick ticking at 1 kHz, -icount shift=0 with the idle time skipped, -no-reboot so that a
# watchdog reset would end the run), and compares commands and actions bit for bit. The host
# replay also compares its commands (so the MCU's, equal to them) with those the SIL run's
# firmware sent. Fails when the MCU's worst control tick passes its budget of 10,000
# instructions, when the image missed a timer tick, or when its stack passed 2 KiB.
# Usage: run_replay.sh BOOGIE HOST_REPLAY MACHINE IMAGE
set -euo pipefail
boogie=$1 host=$2 machine=$3 image=$4
here=$(cd "$(dirname "$0")" && pwd)
if [[ ! -f $image ]]; then
  echo "mcu: no image $image (build the cross presets first: tools/scripts/test-all.sh does)" >&2
  exit 1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$boogie" walk --duration 10 --commands "$here/replay_commands.csv" --no-plots --out "$work/sil" >/dev/null
"$here/make_stimulus.py" "$work/sil" "$work/stimulus.bin" >/dev/null
case $machine in
  mps2-an386) addr=0x21000000 ;;
  mps2-an500) addr=0x60000000 ;;
  *) echo "mcu: no PSRAM address for $machine" >&2; exit 1 ;;
esac
host_out=$("$host" "$work/stimulus.bin" "$work/stimulus.bin.commands") || { echo "mcu: the host replay failed: $host_out" >&2; exit 1; }
expected=$(head -n 1 <<<"$host_out")
sil=$(sed -n 2p <<<"$host_out")
if ! got=$(timeout 240 qemu-system-arm -machine "$machine" -display none -chardev stdio,id=semihost \
  -semihosting-config enable=on,target=native,chardev=semihost -icount shift=0,sleep=off -no-reboot \
  -device loader,file="$work/stimulus.bin",addr=$addr -kernel "$image" </dev/null | tr -d '\r'); then
  echo "mcu: QEMU failed on $image" >&2
  exit 1
fi
echo "host: $expected"
echo "$machine: $got"
if [[ "$(head -n 1 <<<"$got")" != "boogie-app: start" ]]; then echo "mcu: the image did not start: $got" >&2; exit 1; fi
got=$(tail -n +2 <<<"$got")
first=$(head -n 1 <<<"$got")
if [[ "$first" != "$expected" ]]; then echo "mcu: the MCU's commands or actions differ from the host's" >&2; exit 1; fi
ticks=$(sed -E 's/.* ticks ([0-9]+) .*/\1/' <<<"$first")
if [[ "${first##* dropped }" != 0 ]]; then echo "mcu: frames dropped (more than a bus tick may bring): $first" >&2; exit 1; fi
if (( ticks < 10000 )); then echo "mcu: only $ticks ticks replayed (a 10 s run has 10,000)" >&2; exit 1; fi
second=$(sed -n 2p <<<"$got")
stack=${second##* stack-bytes }
if [[ ! $stack =~ ^[0-9]+$ ]] || (( stack > 2048 )); then echo "mcu: the stack reached $stack B, beyond its 2 KiB: $second" >&2; exit 1; fi
missed=$(sed -E 's/.* missed-timer-ticks ([0-9]+) .*/\1/' <<<"$second")
if [[ $missed != 0 ]]; then echo "mcu: the loop missed $missed timer ticks: $second" >&2; exit 1; fi
# The control tick's budget (docs/ARCHITECTURE.md, "The MCU port"): its worst over the 10,000 ticks.
control_max=$(sed -E 's/.* control [0-9]+ max ([0-9]+) .*/\1/' <<<"$second")
if [[ ! $control_max =~ ^[0-9]+$ ]] || (( control_max > 10000 )); then
  echo "mcu: the worst control tick took ${control_max} instructions, over its budget of 10,000: $second" >&2
  exit 1
fi
# Against the SIL run's own commands: every one there, the same enable bits and tick stamps, and
# torques within one count (1 mN m): the SIL's firmware computes in double, the replay in float.
read -r _ sil_n _ sil_equal _ sil_worst _ sil_flags <<<"$sil"
if (( sil_n != ticks * 6 || sil_flags != 0 || sil_worst > 1 )); then
  echo "mcu: the replay's commands differ from the SIL run's: $sil" >&2
  exit 1
fi
read -r text data bss _ < <(arm-none-eabi-size "$image" | tail -n 1)
echo "[figure] $machine firmware image: flash $((text + data)) B (budget 98304), static RAM $((data + bss)) B (budget 16384), stack $stack B (budget 2048)"
echo "[figure] $machine: a recorded 10 s SIL run ($first) replayed bit for bit as on the host; against the SIL run's own $sil_n commands: $sil_equal equal, the others within $sil_worst count (float against double); the firmware's own $second (control budget 10000)"
