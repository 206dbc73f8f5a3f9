#!/bin/bash
# Hardware-in-the-loop over real kernel SocketCAN: boots Debian's kernel under QEMU (TCG: no
# KVM here) with an initramfs that holds busybox, iproute2, can-utils' candump and the boogie
# executable with their libraries; loads can, can-raw, can-dev and vcan, creates vcan0..5 with
# the CAN FD MTU, and runs a lock-stepped walk over them with candump as an independent client.
# The VM's console carries the results back between markers; this script prints them to stdout.
#
# Then the same walk with the firmware on vcan0..2 and the plant on vcan3..5, a proxy node
# between them injecting FAULTS (`boogie walk --firmware-can ... --faults FAULTS`).
#
# Usage: run_vm.sh BOOGIE_EXE WORK_DIR FAULTS [walk options...]
# The kernel package is the one tools/scripts/install-deps.sh keeps in /var/cache/boogie-hil.
set -euo pipefail

boogie=$1
work=$2
faults=$3
shift 3
walk_args=("$@")

kernel_deb=$(ls /var/cache/boogie-hil/linux-image-*-amd64_*.deb 2>/dev/null | sort | tail -n 1 || true)
if [ -z "$kernel_deb" ]; then
  echo "hil: no kernel package in /var/cache/boogie-hil (run tools/scripts/install-deps.sh)" >&2
  exit 2
fi

rm -rf "$work"
mkdir -p "$work/kernel" "$work/root"/{bin,sbin,dev,proc,sys,out,lib/modules,tmp}
dpkg-deb -x "$kernel_deb" "$work/kernel"
version=$(ls "$work/kernel/lib/modules" | head -n 1)
modules="$work/kernel/lib/modules/$version/kernel"
for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
  cp "$modules/$m" "$work/root/lib/modules/"
done

# Executables and every shared library they load, at the same paths.
copy_with_libs() {
  local exe=$1 dest=$2
  cp "$exe" "$work/root/$dest"
  ldd "$exe" | awk '/=> \//{print $3} /^\t\/lib/{print $1}' | while read -r lib; do
    mkdir -p "$work/root$(dirname "$lib")"
    cp -L "$lib" "$work/root$lib"
  done
}
cp /bin/busybox "$work/root/bin/busybox"
for applet in sh mount insmod cat echo sleep kill wc poweroff mkdir; do ln -s busybox "$work/root/bin/$applet"; done
copy_with_libs "$(readlink -f /sbin/ip)" bin/ip
copy_with_libs /usr/bin/candump bin/candump
copy_with_libs "$boogie" bin/boogie

{
  echo '#!/bin/sh'
  echo 'mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev'
  echo 'for m in can can-raw can-dev vcan; do insmod /lib/modules/$m.ko || echo "HIL-ERROR insmod $m"; done'
  echo 'for i in 0 1 2 3 4 5; do ip link add dev vcan$i type vcan && ip link set vcan$i mtu 72 && ip link set vcan$i up || echo "HIL-ERROR vcan$i"; done'
  echo 'echo HIL-BOOTED'
  echo 'for i in 0 1 2; do candump -L vcan$i > /out/candump-vcan$i.log & done'
  echo 'sleep 1'
  printf 'boogie walk --policy none --can socketcan:vcan0 --no-plots --out /out'
  printf ' %q' "${walk_args[@]}"
  echo ' > /out/walk.txt 2>&1; echo "HIL-WALK-EXIT $?"'
  echo 'sleep 1; kill %1 %2 %3 2>/dev/null; sleep 1'
  # The same walk as two processes: the firmware's Linux port and the simulator, over vcan.
  echo 'mkdir -p /out/sim'
  echo 'boogie fw --can socketcan:vcan0 --json > /out/fw.json 2>&1 & fw=$!'
  printf 'boogie sim --can socketcan:vcan0 --no-plots --out /out/sim'
  printf ' %q' "${walk_args[@]}"
  echo ' > /out/sim.txt 2>&1; echo "HIL-SIM-EXIT $?"'
  echo 'wait $fw; echo "HIL-FW-EXIT $?"'
  # Faults on SocketCAN: the firmware's buses vcan0..2, the plant's vcan3..5, the proxy between.
  echo 'mkdir -p /out/faults'
  printf 'boogie walk --policy none --can socketcan:vcan3 --firmware-can socketcan:vcan0 --faults %q --no-plots --out /out/faults' "$faults"
  printf ' %q' "${walk_args[@]}"
  echo ' > /out/faults.txt 2>&1; echo "HIL-FAULTS-EXIT $?"'
  echo 'echo HIL-BEGIN-FAULTS-SUMMARY; cat /out/faults/summary.json; echo HIL-END-FAULTS-SUMMARY'
  echo 'echo HIL-BEGIN-FAULTS-WALK; cat /out/faults.txt; echo HIL-END-FAULTS-WALK'
  echo 'echo HIL-BEGIN-SIM-SUMMARY; cat /out/sim/summary.json; echo HIL-END-SIM-SUMMARY'
  echo 'echo HIL-BEGIN-FW; cat /out/fw.json; echo HIL-END-FW'
  echo 'echo HIL-BEGIN-SUMMARY; cat /out/summary.json; echo HIL-END-SUMMARY'
  echo 'echo HIL-BEGIN-WALK; cat /out/walk.txt; echo HIL-END-WALK'
  echo 'for i in 0 1 2; do echo "HIL-CANDUMP vcan$i $(wc -l < /out/candump-vcan$i.log) $(wc -l < /out/can$i.log)"; done'
  echo 'echo HIL-DONE'
  echo 'poweroff -f'
} > "$work/root/init"
chmod +x "$work/root/init"
(cd "$work/root" && find . | cpio -o -H newc --quiet | gzip -1 > "$work/initrd.gz")

timeout 900 qemu-system-x86_64 -machine q35 -cpu max -m 2048 -smp 1 -nographic -no-reboot \
  -kernel "$work/kernel/boot/vmlinuz-$version" -initrd "$work/initrd.gz" \
  -append "console=ttyS0 panic=-1 quiet" < /dev/null | tr -d '\r'
