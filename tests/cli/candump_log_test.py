#!/usr/bin/python3
"""The candump logs of `boogie walk`, read by python-can (Debian's python3-can): every bus's
frame count and per-id counts match summary.json, and the frames are CAN FD with bit-rate switch
on the default topology. Usage: candump_log_test.py BOOGIE_EXE"""
import json
import subprocess
import sys
import tempfile

import can


def main() -> int:
    boogie = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="boogie-candump-") as out:
        subprocess.run([boogie, "walk", "--duration", "1", "--no-plots", "--out", out], check=True, stdout=subprocess.DEVNULL)
        with open(f"{out}/summary.json") as f:
            summary = json.load(f)
        failures = 0
        if len(summary["bus"]["buses"]) != 3:  # the default topology's can0..can2
            print(f"the summary names {len(summary['bus']['buses'])} buses, not the default topology's 3", file=sys.stderr)
            failures += 1
        for bus in summary["bus"]["buses"]:
            frames = list(can.CanutilsLogReader(f"{out}/{bus['name']}.log"))
            ids = {}
            for frame in frames:
                key = f"0x{frame.arbitration_id:03X}"
                ids[key] = ids.get(key, 0) + 1
            checks = {
                "frame count": len(frames) == bus["frames"] == bus["logged"] > 0,
                "ids": ids == bus["frames_by_id"],
                "CAN FD with bit-rate switch": all(fr.is_fd and fr.bitrate_switch for fr in frames),
                "time order": all(a.timestamp <= b.timestamp for a, b in zip(frames, frames[1:])),
            }
            for name, ok in checks.items():
                if not ok:
                    print(f"{bus['name']}: {name} does not match the summary", file=sys.stderr)
                    failures += 1
            print(f"{bus['name']}: {len(frames)} frames, {len(ids)} ids, all as summary.json counts them")
        print(f"{0 if failures else 1} passed, {1 if failures else 0} failed")
        return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
