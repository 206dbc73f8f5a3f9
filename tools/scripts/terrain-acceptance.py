#!/usr/bin/python3
"""Issue 22's acceptance table for a policy: every condition over EPISODES episodes on seeds that
training never used (9000 on), through the wire, beside the best fixed setting (a sweep over
constant actions on the same seeds). Every figure comes from `boogie eval --json`.

Usage: tools/scripts/terrain-acceptance.py BOOGIE_EXE POLICY [--episodes N] [--sweep-episodes N]
                                           [--only SUBSTRING] [--json FILE]
Prints a Markdown table; --json writes every eval's report beside it (through a temporary file).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

FIRST_SEED = 9000
EARTH = 9.80665
GRAVITY = {"earth": EARTH, "mars": 3.721, "moon": 1.62}

# label, required (text), the check on (falls, episodes), eval's world options, gravity
CONDITIONS = [
    ("rough 1 cm", "0 falls", lambda f, n: f == 0, ["--terrain", "rough:0.01"], "earth"),
    ("rough 2 cm", ">= 95 % without a fall", lambda f, n: n - f >= 0.95 * n, ["--terrain", "rough:0.02"], "earth"),
    ("steps 2 cm", ">= 90 % without a fall", lambda f, n: n - f >= 0.90 * n, ["--terrain", "steps:0.02"], "earth"),
    ("slope 15 deg up", "0 falls", lambda f, n: f == 0, ["--terrain", "slope:15"], "earth"),
    ("slope 15 deg down", "0 falls", lambda f, n: f == 0, ["--terrain", "slope:-15"], "earth"),
    ("slope 20 deg up", ">= 90 % without a fall", lambda f, n: n - f >= 0.90 * n, ["--terrain", "slope:20"], "earth"),
    ("slope 20 deg down", ">= 90 % without a fall", lambda f, n: n - f >= 0.90 * n, ["--terrain", "slope:-20"], "earth"),
    ("payload +50 %, flat", "0 falls", lambda f, n: f == 0, ["--payload", "0.5"], "earth"),
    ("10 ms latency, flat", "0 falls", lambda f, n: f == 0, ["--latency-ms", "10"], "earth"),
    ("rough 1 cm, mars", "0 falls", lambda f, n: f == 0, ["--terrain", "rough:0.01"], "mars"),
    ("rough 1 cm, moon", "0 falls", lambda f, n: f == 0, ["--terrain", "rough:0.01"], "moon"),
]

# The fixed settings: the default preset's tripod action (mu, even legs' lag, odd legs' lag); mu's
# span is 0 in that preset, so the sweep is over the lags, equal and apart.
SWEEP = [(0.0, a, b) for a in (-1.0, -0.5, 0.0, 0.5, 1.0) for b in (-1.0, -0.5, 0.0, 0.5, 1.0) if a == b or (a, b) in ((-1.0, -0.5), (-0.5, -1.0))]


def command_for(gravity, vx):
    """The command Froude-scaled to the gravity, truncated into the firmware's scaled bounds."""
    s = math.sqrt(GRAVITY[gravity] / EARTH)
    return math.trunc(vx * s * 1e4) / 1e4


def evaluate(boogie, who, world, gravity, vx, episodes):
    cmd = [boogie, "eval", *who, "--episodes", str(episodes), "--seed", str(FIRST_SEED), "--gravity", gravity,
           f"--command={command_for(gravity, vx)},0", *world, "--json"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"terrain-acceptance: {' '.join(cmd)} failed: {done.stderr.strip()}")
    return json.loads(done.stdout)


def cell(j):
    progress = "-" if j["mean_progress"] is None else f"{100 * j['mean_progress']:.0f} %"
    return f"{j['falls']} falls, {j['successes']}/{j['episodes']} succeed, progress {progress}"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("boogie")
    p.add_argument("policy")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--sweep-episodes", type=int, default=20, help="episodes per fixed setting in the sweep (0: no sweep)")
    p.add_argument("--vx", type=float, default=0.3, help="the command on earth [m/s], Froude-scaled elsewhere")
    p.add_argument("--only", default="", help="run the conditions whose label contains this")
    p.add_argument("--json", help="write every report here")
    a = p.parse_args()
    rows, reports = [], []
    print(f"| condition | required | policy ({a.episodes} episodes) | best fixed setting | its result | met |")
    print("| --- | --- | --- | --- | --- | --- |")
    for label, required, check, world, gravity in CONDITIONS:
        if a.only not in label:
            continue
        policy = evaluate(a.boogie, ["--policy", a.policy], world, gravity, a.vx, a.episodes)
        best, best_report = None, None
        if a.sweep_episodes > 0:
            scored = []
            for action in SWEEP:
                r = evaluate(a.boogie, ["--action=" + ",".join(f"{x:g}" for x in action)], world, gravity, a.vx, a.sweep_episodes)
                scored.append(((r["successes"], r["reward_mean"]), action))
            best = max(scored)[1]
            best_report = evaluate(a.boogie, ["--action=" + ",".join(f"{x:g}" for x in best)], world, gravity, a.vx, a.episodes)
        met = check(policy["falls"], policy["episodes"])
        fixed = "-" if best is None else ",".join(f"{x:g}" for x in best)
        print(f"| {label} | {required} | {cell(policy)} | {fixed} | {'-' if best_report is None else cell(best_report)} | {'yes' if met else 'NO'} |",
              flush=True)
        reports.append({"condition": label, "required": required, "met": met, "policy": policy, "best_fixed_action": best, "best_fixed": best_report})
    if a.json:
        directory = os.path.dirname(os.path.abspath(a.json))
        with tempfile.NamedTemporaryFile("w", dir=directory, delete=False, suffix=".tmp") as f:
            json.dump(reports, f, indent=2)
        os.replace(f.name, a.json)


if __name__ == "__main__":
    main()
