#!/usr/bin/python3
"""An analysis of a `boogie cpg` CSV written apart from the C++ one, to check what `boogie cpg` prints.

    python3 tests/cli/cpg_csv_check.py out/w.csv

prints, for the six coxa oscillators (x_L1_hip .. x_L6_hip):
    lag_deg  L1..L6   when each leg sets down after leg 1, in the last full cycle of leg 1 [deg, 0..360)
    duty     L1..L6   the fraction of a cycle spent descending, averaged over the cycles that start
                      in the second half of the run

The C++ side (tools/analysis) finds an extreme as the vertex of a parabola through three samples.
This one finds it where the sampled derivative changes sign, by linear interpolation between the
midpoints of the two steps around it. Both treat a run of equal samples (the controller's CPG
holds its state between its steps) as one sample at the run's first time.
"""
import csv
import sys


def extremes(times, values):
    """(maxima, minima): times where the step-to-step slope changes sign."""
    t, x = [], []
    for ti, xi in zip(times, values):
        if x and xi == x[-1]:
            continue
        t.append(ti)
        x.append(xi)
    maxima, minima = [], []
    for i in range(1, len(x) - 1):
        s0 = (x[i] - x[i - 1]) / (t[i] - t[i - 1])
        s1 = (x[i + 1] - x[i]) / (t[i + 1] - t[i])
        if (s0 > 0) == (s1 > 0):
            continue
        m0 = 0.5 * (t[i - 1] + t[i])
        m1 = 0.5 * (t[i] + t[i + 1])
        at = m0 + (m1 - m0) * s0 / (s0 - s1)
        (maxima if s0 > 0 else minima).append(at)
    return maxima, minima


def main(argv):
    if len(argv) != 2:
        print("usage: cpg_csv_check.py CSV", file=sys.stderr)
        return 2
    with open(argv[1], newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    times = [float(r[0]) for r in rows]
    legs = []
    for leg in range(1, 7):
        col = header.index(f"x_L{leg}_hip")
        legs.append(extremes(times, [float(r[col]) for r in rows]))
    half_s = 0.5 * times[-1]

    ref = legs[0][0]
    lags = []
    for maxima, _ in legs:
        lag = None
        for k in range(len(ref) - 1):
            later = [m for m in maxima if m >= ref[k] - 1e-9]
            if not later:
                break
            lag = ((later[0] - ref[k]) / (ref[k + 1] - ref[k])) % 1.0
        lags.append(lag)

    duties = []
    for maxima, minima in legs:
        fractions = []
        for k in range(len(maxima) - 1):
            if maxima[k] < half_s:
                continue
            after = [m for m in minima if m >= maxima[k]]
            if after and after[0] <= maxima[k + 1]:
                fractions.append((after[0] - maxima[k]) / (maxima[k + 1] - maxima[k]))
        duties.append(sum(fractions) / len(fractions) if fractions else None)

    if None in lags or None in duties:
        print(f"{argv[1]}: too few cycles to measure", file=sys.stderr)
        return 1
    print("lag_deg " + " ".join(f"{360.0 * v:.2f}" for v in lags))
    print("duty " + " ".join(f"{v:.4f}" for v in duties))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
