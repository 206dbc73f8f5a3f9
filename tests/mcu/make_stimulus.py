#!/usr/bin/python3
"""The stimulus of the MCU replay from a recorded SIL run: every frame the plant's nodes sent on the
buses (the candump logs of `boogie walk --out DIR`, one per bus), in the order the buses
delivered them, as fixed 16-byte records the firmware's stimulus driver reads
(firmware/port/mps2/include/boogie/mps2/stimulus_can.hpp):

  u8[8] magic "BGSTIM01", u32 record count, u32 0
  per record: u16 id, u8 bus, u8 length, u8[8] data, u32 0

The firmware's own frames (leg commands 0x100-0x105, its heartbeat 0x701) are left out: the
replayed firmware makes its own. The commands the SIL run's firmware sent go to OUT.commands,
for the replay to compare with its own: the same header with magic "BGCMDS01", then per tick
the six legs' commands in leg order, each an 8-byte record of the frame's data.

Usage: make_stimulus.py LOGDIR OUT
"""
import os
import struct
import sys

import can

COMMAND_IDS = range(0x100, 0x106)  # the six leg commands
FIRMWARE_IDS = set(COMMAND_IDS) | {0x701}  # and the firmware's heartbeat


def write_atomically(path, body):
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(body)
    os.replace(tmp, path)


def main(logdir, out):
    frames = []
    commands = {leg: [] for leg in range(len(COMMAND_IDS))}  # each leg's, in the order its bus carried them
    for bus in range(8):
        path = os.path.join(logdir, "can%d.log" % bus)
        if not os.path.exists(path):
            break
        for m in can.CanutilsLogReader(path):
            if m.arbitration_id in COMMAND_IDS:
                commands[m.arbitration_id - COMMAND_IDS[0]].append(bytes(m.data).ljust(8, b"\0")[:8])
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
    # A leg gets one command a tick: its k-th is tick k's.
    ticks = min(len(c) for c in commands.values())
    expected = bytearray(b"BGCMDS01" + struct.pack("<II", ticks, 0))
    for k in range(ticks):
        for leg in range(len(COMMAND_IDS)):
            expected += commands[leg][k]
    write_atomically(out, body)
    write_atomically(out + ".commands", expected)
    print("%d frames, %d bytes; %d ticks of the SIL run's commands" % (len(frames), len(body), ticks))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
