#!/usr/bin/env python3
"""How correlated a store's flow-rate blocks are, and what that does to Q's standard error.

The figures of docs/model.md, "Flow rate", from a run store (a quick validation's runs.sqlite):

    python3 bench/validation/flow_rate_errors.py runs.sqlite [more.sqlite ...]

prints the blocks' autocorrelation by lag, pooled over the runs with its standard error, and
the root-mean-square ratio of the batch-means error (core/measure/flow_rate_error.cc, batches
of 8 blocks) to std/√n. Runs of one point with several seeds (same parameters, other seeds) are
compared with their own spread: the spread of their Q against the rms of each error (a run of
the same point and seed in two stores counts once). Only the standard library: it reads the
stores' runs and flow_blocks tables directly.
"""
import math
import sqlite3
import statistics
import sys
from collections import defaultdict

BATCH_BLOCKS = 8  # kFlowRateBatchBlocks
LAGS = 6


def batch_means_sem(q, batch=BATCH_BLOCKS):
    """Overlapping batch means, as core/measure/flow_rate_error.cc computes it."""
    n = len(q)
    if n < 2:
        return 0.0
    b = min(max(batch, 1), max(1, n // 4))
    mean = sum(q) / n
    squares = sum((sum(q[j:j + b]) / b - mean) ** 2 for j in range(n - b + 1))
    return math.sqrt(b * squares / ((n - b + 1) * (n - b)))


def naive_sem(q):
    return statistics.stdev(q) / math.sqrt(len(q))


def autocorrelation(q, lag):
    mean = sum(q) / len(q)
    d = [v - mean for v in q]
    return sum(d[k] * d[k + lag] for k in range(len(d) - lag)) / sum(v * v for v in d)


def main(paths):
    blocks = {}
    points = defaultdict(set)
    for path in paths:
        db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        runs = db.execute(
            "SELECT run_id, hopper_angle_deg, orifice_radius_cm, gap_over_d, plate_friction, "
            "width_cm, bead_count, reinject, seed FROM runs ORDER BY run_id").fetchall()
        for run_id, *point, seed in runs:
            q = [r for (r,) in db.execute(
                "SELECT rate_beads_per_s FROM flow_blocks WHERE run_id = ? ORDER BY block",
                (run_id,))]
            key = (tuple(point), seed)
            if len(q) >= 16 and key not in blocks:
                blocks[key] = q
                points[tuple(point)].add(key)
    if not blocks:
        sys.exit("no run with 16 blocks or more")
    print(f"{len(blocks)} runs of 16 blocks or more")
    for lag in range(1, LAGS + 1):
        r = [autocorrelation(q, lag) for q in blocks.values()]
        print(f"  lag {lag}: autocorrelation {statistics.mean(r):+.3f} "
              f"± {statistics.stdev(r) / math.sqrt(len(r)):.3f}")
    ratio2 = [(batch_means_sem(q) / naive_sem(q)) ** 2 for q in blocks.values()]
    print(f"  batch means over std/√n: rms {math.sqrt(statistics.mean(ratio2)):.2f}, "
          f"from {math.sqrt(min(ratio2)):.2f} to {math.sqrt(max(ratio2)):.2f}")
    for point, keys in points.items():
        if len(keys) < 3:
            continue
        qs = [blocks[k] for k in keys]
        spread = statistics.stdev(statistics.mean(q) for q in qs)
        rms = lambda f: math.sqrt(statistics.mean(f(q) ** 2 for q in qs))
        print(f"  point {point}: {len(keys)} seeds, spread of Q {spread:.0f} beads/s, "
              f"rms std/√n {rms(naive_sem):.0f}, rms batch means {rms(batch_means_sem):.0f}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: flow_rate_errors.py RUNS.sqlite [MORE.sqlite ...]")
    main(sys.argv[1:])
