#!/usr/bin/python3
"""Hardware-in-the-loop: a lock-stepped tripod walk over real kernel SocketCAN (vcan0..2 in a
QEMU VM), run as `boogie walk` and as `boogie sim` + `boogie fw` in two processes, gives the same
summary metrics, to the last digit, as over the userspace virtual bus and over the local bus (the
default) on the host; candump, an independent client in the VM, sees exactly the
frames boogie logged. Then faults on SocketCAN: the firmware on vcan0..2, the plant on vcan3..5,
a proxy node between them injecting FAULTS gives the walk, fault counts and firmware reactions of
the same faults on the host's virtual bus. Usage: hil_test.py BOOGIE_EXE WORK_DIR"""
import json
import os
import subprocess
import sys
import tempfile
import time

DURATION = "2"
# Every kind whose decision is the frame's own (bus/proxy.hpp), injected by the proxy node
# between the firmware's vcan0..2 and the plant's vcan3..5, and by the faulty virtual bus on the
# host: the same walk, counts and reactions. (No servo stop: a stopped node hears nothing, so a
# corrupted command to it is caught by no one, and every corruption here must be caught.)
FAULTS = "loss=0.05,corrupt=0.02,duplicate=0.01,delay=0.1,jitter=0.6,bus-off=can2@0.8+0.05,babble=can1@1.2+0.03,seed=7"
# Of the bus section, what the proxy and the faulty bus must agree on.
FAULT_BUS_KEYS = ("e2e_faults", "e2e_crc_errors", "rejected_frames", "safe_entries", "firmware_states", "servo_timeout_leg_ticks",
                  "frames_from_plant", "frames_from_firmware", "frames_to_firmware")
# Everything but the bus section and the wall clock must agree on every path.
SKIP = {"bus", "wall_time_s", "real_time_factor"}
# The servo limit, checked where a broken one would show (the plant clamps what it applies): the
# controller's torques before quantisation, and every command frame the servos accepted.
TORQUE_LIMIT_NM = 10.0
CONTROLLER_TORQUE = "max_abs_controller_torque_Nm"
COMMAND_TORQUE = "max_abs_command_torque_Nm"


def torque_failures(what: str, summary: dict) -> list:
    out = []
    if summary[CONTROLLER_TORQUE] is None or summary[CONTROLLER_TORQUE] > TORQUE_LIMIT_NM:
        out.append(f"{what}: controller torque {summary[CONTROLLER_TORQUE]} N m beyond the limit")
    if summary[COMMAND_TORQUE] > TORQUE_LIMIT_NM:
        out.append(f"{what}: command frame torque {summary[COMMAND_TORQUE]} N m beyond the limit")
    return out


def between(text: str, begin: str, end: str) -> str:
    return text.split(begin, 1)[1].split(end, 1)[0]


def host_summary(boogie: str, *extra: str) -> dict:
    with tempfile.TemporaryDirectory(prefix="boogie-hil-host-") as out:
        subprocess.run([boogie, "walk", "--duration", DURATION, "--policy", "none", "--no-plots", "--out", out, *extra],
                       check=True, stdout=subprocess.DEVNULL)
        with open(f"{out}/summary.json") as f:
            return json.load(f)


def main() -> int:
    boogie, work = sys.argv[1], sys.argv[2]
    start = time.monotonic()
    vm = subprocess.run(["bash", f"{sys.path[0]}/run_vm.sh", boogie, work, FAULTS, "--duration", DURATION], capture_output=True, text=True,
                        check=False)
    console = vm.stdout
    seconds = time.monotonic() - start
    failures = []
    if "HIL-DONE" not in console:
        print(console[-3000:], vm.stderr[-2000:], file=sys.stderr)
        print("0 passed, 1 failed")
        return 1
    if "HIL-ERROR" in console:
        failures.append("the VM could not set up CAN: " + console.split("HIL-ERROR", 1)[1].splitlines()[0])
    if "HIL-WALK-EXIT 0" not in console:
        failures.append("the walk in the VM failed: " + between(console, "HIL-BEGIN-WALK", "HIL-END-WALK"))
    if "HIL-SIM-EXIT 0" not in console or "HIL-FW-EXIT 0" not in console:
        failures.append("boogie sim and boogie fw in the VM failed: " + between(console, "HIL-BEGIN-FW", "HIL-END-FW"))
    vcan = json.loads(between(console, "HIL-BEGIN-SUMMARY", "HIL-END-SUMMARY"))
    vcan_processes = json.loads(between(console, "HIL-BEGIN-SIM-SUMMARY", "HIL-END-SIM-SUMMARY"))
    virtual = host_summary(boogie, "--can", f"virtual:hil-{os.getpid()}")
    local = host_summary(boogie)
    report = json.loads(between(console, "HIL-BEGIN-FW", "HIL-END-FW"))
    # With `boogie fw` as its own process the simulator cannot see the controller: the firmware reports it.
    vcan_processes[CONTROLLER_TORQUE] = report[CONTROLLER_TORQUE]
    for key in sorted(set(vcan) - SKIP):
        if not (vcan[key] == vcan_processes[key] == virtual[key] == local[key]):
            failures.append(f"{key}: vcan {vcan[key]} vcan with sim and fw {vcan_processes[key]} virtual {virtual[key]} local {local[key]}")
    failures += torque_failures("the walk over vcan", vcan) + torque_failures("boogie sim and boogie fw over vcan", vcan_processes)
    if "HIL-FAULTS-EXIT 0" not in console:
        failures.append("the faulty walk through the proxy failed: " + between(console, "HIL-BEGIN-FAULTS-WALK", "HIL-END-FAULTS-WALK"))
    else:
        proxied = json.loads(between(console, "HIL-BEGIN-FAULTS-SUMMARY", "HIL-END-FAULTS-SUMMARY"))
        faulty = host_summary(boogie, "--faults", FAULTS)
        for key in sorted(set(proxied) - SKIP):
            if proxied[key] != faulty[key]:
                failures.append(f"faults, {key}: through the proxy on vcan {proxied[key]}, on the faulty virtual bus {faulty[key]}")
        for key in FAULT_BUS_KEYS:
            if proxied["bus"][key] != faulty["bus"][key]:
                failures.append(f"faults, bus {key}: through the proxy on vcan {proxied['bus'][key]}, on the faulty virtual bus {faulty['bus'][key]}")
        for a, b in zip(proxied["bus"]["buses"], faulty["bus"]["buses"]):
            if a["faults"] != b["faults"]:
                failures.append(f"faults on {a['name']}: through the proxy on vcan {a['faults']}, on the faulty virtual bus {b['faults']}")
        states = proxied["bus"]["firmware_states"]
        if not proxied["bus"]["proxy"] or proxied["bus"]["path"] != "socketcan":
            failures.append("the faulty walk did not run over SocketCAN through the proxy")
        failures += torque_failures("faults through the proxy", proxied)
        if proxied["fell"] or len(states) < 4 or states[-1][1] != "operational":
            failures.append(f"faults through the proxy: fell {proxied['fell']}, states {states}")
        lost = sum(b["faults"]["lost"] for b in proxied["bus"]["buses"])
        corrupted = sum(b["faults"]["corrupted"] for b in proxied["bus"]["buses"])
        caught = proxied["bus"]["e2e_crc_errors"]["firmware"] + proxied["bus"]["e2e_crc_errors"]["plant"]
        print(f"[figure] HIL faults through the proxy on vcan ({FAULTS}): {lost} lost, {corrupted} corrupted, {caught} caught by the CRC, "
              f"{len(states)} state changes, {proxied['distance_m']:.6f} m; equal to the faulty virtual bus: "
              f"{not any(f.startswith('faults') for f in failures)}")
        if corrupted != caught:
            failures.append(f"faults through the proxy: {corrupted} corrupted, {caught} caught")
    if report["end"] != "idle" or report["ticks"] != int(float(DURATION) * 1000) or report["rejected"] != 0:
        failures.append(f"boogie fw in the VM: {report}")
    if vcan["bus"]["path"] != "socketcan":
        failures.append("the VM's walk did not run over SocketCAN")
    logged = {b["name"]: b["logged"] for b in vcan["bus"]["buses"]}
    candumps = [line.split() for line in console.splitlines() if line.startswith("HIL-CANDUMP")]
    if len(candumps) != len(logged):
        failures.append(f"candump ran on {len(candumps)} interfaces, the walk used {len(logged)} buses")
    for _, iface, candump_lines, boogie_lines in candumps:
        if candump_lines != boogie_lines or int(candump_lines) == 0:
            failures.append(f"{iface}: candump saw {candump_lines} frames, boogie logged {boogie_lines}")
    if sorted(int(c[3]) for c in candumps) != sorted(logged.values()):
        failures.append(f"the candump logs' lines {[c[3] for c in candumps]} are not the frames the summary says were logged {logged}")
    frames = sum(logged.values())
    for f in failures:
        print(f, file=sys.stderr)
    print(f"[figure] HIL: {DURATION} s tripod walk over vcan0..2 in a TCG VM ({seconds:.0f} s in all): {frames} frames, "
          f"candump agrees on every bus, metrics of the walk and of boogie sim + boogie fw as two processes equal to the "
          f"virtual and the local bus: {not failures}")
    print(f"{0 if failures else 1} passed, {1 if failures else 0} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
