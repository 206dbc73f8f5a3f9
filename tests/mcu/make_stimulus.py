#!/usr/bin/python3
"""The stimulus of the MCU replay from a recorded SIL run: every frame the plant's nodes sent on the
buses (the candump logs of `boogie walk --bus can --out DIR`, one per bus), in the order the buses
delivered them, as fixed 16-byte records the firmware's stimulus driver reads
(firmware/port/mps2/include/boogie/mps2/stimulus_can.hpp):

  u8[8] magic "BGSTIM01", u32 record count, u32 0
  per record: u16 id, u8 bus, u8 length, u8[8] data, u32 0

The firmware's own frames (leg commands 0x100-0x105, its heartbeat 0x701) are left out: the
replayed firmware makes its own.

Usage: make_stimulus.py LOGDIR OUT
"""
import os
import struct
import sys

import can

FIRMWARE_IDS = set(range(0x100, 0x106)) | {0x701}


def main(logdir, out):
    frames = []
    for bus in range(8):
        path = os.path.join(logdir, "can%d.log" % bus)
        if not os.path.exists(path):
            break
        for m in can.CanutilsLogReader(path):
            if m.arbitration_id in FIRMWARE_IDS:
                continue
            frames.append((m.timestamp, bus, m.arbitration_id, bytes(m.data)))
    if not frames:
        sys.exit("make_stimulus: no frames in %s/can*.log" % logdir)
    frames.sort(key=lambda f: (f[0], f[1]))  # stable: a tie keeps the bus order
    body = bytearray(b"BGSTIM01" + struct.pack("<II", len(frames), 0))
    for _, bus, ident, data in frames:
        if len(data) > 8:
            sys.exit("make_stimulus: a frame of %d bytes (id 0x%03X)" % (len(data), ident))
        body += struct.pack("<HBB8sI", ident, bus, len(data), data.ljust(8, b"\0"), 0)
    tmp = out + ".tmp"
    with open(tmp, "wb") as f:
        f.write(body)
    os.replace(tmp, out)
    print("%d frames, %d bytes" % (len(frames), len(body)))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
