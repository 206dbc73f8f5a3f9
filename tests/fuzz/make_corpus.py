#!/usr/bin/env python3
"""Regenerates tests/fuzz/corpus/ from the project's own outputs (run from the repository root):
a 0.01 s walk of build/release's `boogie walk` (its candump logs and LCM log), a one-episode
`boogie train` (its checkpoint, policy file and LCM log, cut short), the shipped exported policy
and the default topology with variants. Every file stays small (the largest is the shipped blob).

  python3 tests/fuzz/make_corpus.py [WORKDIR]   # WORKDIR defaults to /tmp/boogie-fuzz-seeds
"""
import json
import os
import shutil
import struct
import subprocess
import sys
import zlib

root = os.getcwd()
boogie = os.path.join(root, "build/release/tools/boogie/boogie")
work = sys.argv[1] if len(sys.argv) > 1 else "/tmp/boogie-fuzz-seeds"
out = os.path.join(root, "tests/fuzz/corpus")


def run(*args):
    subprocess.run([boogie, *args], check=True, stdout=subprocess.DEVNULL)


def put(target, name, data):
    d = os.path.join(out, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def lcm_events(path):
    """(channel, raw event bytes) of an LCM log: sync word, event number, utime, lengths, channel, data."""
    d = open(path, "rb").read()
    i, events = 0, []
    while i + 28 <= len(d):
        _, _, _, cl, dl = struct.unpack(">IqqII", d[i:i + 28])
        events.append((d[i + 28:i + 28 + cl].decode(), d[i:i + 28 + cl + dl]))
        i += 28 + cl + dl
    return events


def candump_frames(path):
    """(id, fd, data) of every line of a candump log."""
    frames = []
    for line in open(path):
        stamp, iface, frame = line.split()
        ident, _, data = frame.partition("#")
        fd = data.startswith("#")
        if fd:
            data = data[2:]
        frames.append((int(ident, 16), fd, bytes.fromhex(data)))
    return frames


def with_crc(b):
    return b + struct.pack("<I", zlib.crc32(b) & 0xFFFFFFFF)


os.makedirs(work, exist_ok=True)
if not os.path.isdir(os.path.join(work, "walk")):
    run("walk", "--duration", "0.01", "--no-plots", "--out", os.path.join(work, "walk"))
if not os.path.isfile(os.path.join(work, "train", "checkpoint.bin")):
    run("train", "--episodes", "1", "--threads", "1", "--out", os.path.join(work, "train"))
for t in ["can_frame", "can_dbc", "topology", "policy_blob", "policy_file", "checkpoint", "candump", "lcm_log"]:
    shutil.rmtree(os.path.join(out, t), ignore_errors=True)

# CAN frames: per message id, three of its frames from the walk's buses (fuzz_can_frame's
# framing: id low byte; id high bits | bus << 3 | fd << 7; length | tick-passes bit), and one
# whole tick of can1 (SYNC, feedback, feet, IMU, heartbeats).
by_id = {}
tick = []
for bus, name in enumerate(["can0", "can1", "can2"]):
    for ident, fd, data in candump_frames(os.path.join(work, "walk", name + ".log")):
        by_id.setdefault(ident, []).append((bus, fd, data))
        if name == "can1" and len(tick) < 40:
            tick.append((bus, fd, data, ident))


def frame_bytes(ident, bus, fd, data, advance):
    return bytes([ident & 0xFF, (ident >> 8) | (bus << 3) | (0x80 if fd else 0), len(data) | (0x80 if advance else 0)]) + data


for ident, frames in sorted(by_id.items()):
    put("can_frame", "id_%03x" % ident, b"".join(frame_bytes(ident, b, fd, d, True) for b, fd, d in frames[:3]))
put("can_frame", "tick_can1", b"".join(frame_bytes(i, b, fd, d, i == 0x010) for b, fd, d, i in tick))

# DBC payloads: byte 0 the message's index in the protocol's table (ids in order), then a real
# payload of that id where the walk sent one (e-stop and host frames it does not: zeros).
ids = [0x001, 0x010] + [0x100 + k for k in range(6)] + [0x180, 0x181] + [0x200 + j for j in range(18)] + \
      [0x220 + k for k in range(6)] + [0x230, 0x231, 0x232] + [0x700 + n for n in [0x01, 0x02, 0x03] + list(range(0x10, 0x16)) + [0x20]]
for index, ident in enumerate(ids):
    payload = by_id[ident][0][2] if ident in by_id else bytes(8)
    put("can_dbc", "id_%03x" % ident, bytes([index]) + payload)

# Topologies: the default, classic per leg, and a few variants (what `--topology FILE` reads).
legs = [["servo%d" % k, "foot%d" % k] for k in range(1, 7)]
default = {"rate_hz": 1000, "buses": [
    {"name": "can0", "kind": "fd", "nominal_bps": 1e6, "data_bps": 5e6, "nodes": legs[0] + legs[1] + ["host"]},
    {"name": "can1", "kind": "fd", "nominal_bps": 1e6, "data_bps": 5e6, "nodes": legs[2] + legs[3] + ["imu"]},
    {"name": "can2", "kind": "fd", "nominal_bps": 1e6, "data_bps": 5e6, "nodes": legs[4] + legs[5]}]}
put("topology", "default.json", json.dumps(default, indent=2) + "\n")
classic = {"rate_hz": 1000, "buses": [{"name": "can%d" % k, "kind": "classic", "nominal_bps": 1e6,
                                       "nodes": legs[k] + (["host"] if k == 0 else []) + (["imu"] if k == 2 else [])} for k in range(6)]}
put("topology", "classic-per-leg.json", json.dumps(classic) + "\n")
put("topology", "one-bus-500k.json", json.dumps({"rate_hz": 500, "buses": [{"name": "vcan0", "nominal_bps": 5e5, "data_bps": 2e6,
                                                                             "nodes": sum(legs, []) + ["host", "imu"]}]}) + "\n")
put("topology", "defaults-omitted.json", json.dumps({"buses": [{"name": "a", "nodes": sum(legs[:3], []) + ["host", "imu"]},
                                                               {"name": "b", "nodes": sum(legs[3:], [])}]}) + "\n")
put("topology", "unknown-node.json", '{"buses": [{"name": "can0", "nodes": ["servo7"]}]}\n')

# The shipped exported policy (the firmware's blob), and one cut short.
blob = open(os.path.join(root, "policies/default.bqn"), "rb").read()
put("policy_blob", "default.bqn", blob)
put("policy_blob", "default-head.bqn", blob[:512])

# Trained policy files: a tiny valid one (the shipped preset's sizes around one hidden unit, as
# the writer lays it out) and the head of the shipped one (the target makes its CRC right).
def bstring(s):
    return struct.pack("<Q", len(s)) + s.encode()


def matrix(rows, cols, value):
    return struct.pack("<qq", rows, cols) + struct.pack("<%dd" % (rows * cols), *([value] * (rows * cols)))


sizes = [69, 1, 3]
body = b"BOOGIEPL" + struct.pack("<I", 1) + bstring("default") + bytes([1]) + bstring("fuzz seed") + \
    struct.pack("<Q", len(sizes)) + struct.pack("<%di" % len(sizes), *sizes) + bytes([1])
for k in range(len(sizes) - 1):
    body += matrix(sizes[k + 1], sizes[k], 0.01) + matrix(sizes[k + 1], 1, 0.0)
put("policy_file", "tiny.bin", with_crc(body))
policy = open(os.path.join(work, "train", "policy.bin"), "rb").read()
put("policy_file", "trained-head.bin", policy[:2048])

# Checkpoints: the one-episode run's, cut to its header and first networks (a whole one holds
# six networks, the optimisers and the replay buffer: 500 kB and more).
ck = open(os.path.join(work, "train", "checkpoint.bin"), "rb").read()
put("checkpoint", "head-256.bin", ck[:256])
put("checkpoint", "head-4k.bin", ck[:4096])

# A short candump log of each kind the walk writes (CAN FD frames with bit-rate switch).
for name in ["can0", "can1"]:
    lines = open(os.path.join(work, "walk", name + ".log")).read().splitlines(True)
    put("candump", name + ".log", "".join(lines[:30]))
put("candump", "classic.log", "(1700000000.000100) can0 010#0102030405\n(1700000000.000200) can0 201#00112233445566\n")

# LCM logs: the walk's first ticks (every channel it writes), the training run's evaluation
# episode (reward terms and policy actions), and one event of each channel.
walk = lcm_events(os.path.join(work, "walk", "telemetry.lcmlog"))
train = lcm_events(os.path.join(work, "train", "telemetry.lcmlog"))
put("lcm_log", "walk-head.lcmlog", b"".join(e for _, e in walk[:12]))
put("lcm_log", "train-head.lcmlog", b"".join(e for _, e in train[:16]))
seen = {}
for ch, e in walk + train:
    seen.setdefault(ch, e)
for ch, e in sorted(seen.items()):
    put("lcm_log", ch + ".lcmlog", e)
print("corpus in", out)
