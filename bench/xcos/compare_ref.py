#!/usr/bin/env python3
"""max |theta - reference| of an aeroblocks CSV against the peer's reference CSV (same t grid)."""
import csv
import sys


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {round(float(r["t"]), 9): float(r["theta"]) for r in rows}


ours, ref = load(sys.argv[1]), load(sys.argv[2])
common = sorted(set(ours) & set(ref))
worst = max(abs(ours[t] - ref[t]) for t in common)
print(f"{len(common)} common instants, max |theta - ref| = {worst:.3e} rad")
