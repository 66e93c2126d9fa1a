#!/usr/bin/env python3
"""The run that follows a bed preparation, from a bubble case's run directory (issue 25;
docs/performance-history.md, "The deposited bed over seeds").

Run the case with snapshots often enough to see the jet bubble detach, e.g.

    hsdpm run configs/paper/bubble_uniform.json --out DIR \\
        --set 'output.formats=["csv","hdf5"]' --set output.snapshot_interval=0.01

and give the run directories. Per run it prints:
  - the jet bubble (the largest track of bubble_tracks.csv that was ever a jet region): the
    first snapshot after 0.05 s at which it no longer touches the jet (its detachment), and its
    equivalent diameter at 0.05, 0.1 and 0.15 s;
  - the largest void (analysis.json, the fine grid) at 0.2 s, and where it is;
  - the voids in the bed at t = 0 (the settled bed) and the mean number of bubbles besides the
    largest over 0.15 to 0.2 s (the paper's satellite bubbles);
  - the bottom probe's pressure, mean and standard deviation (probes.csv column p_bottom).
"""
import argparse
import csv
import json
import statistics
from pathlib import Path


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def jet_bubble(run):
    tracks = rows(run / "bubble_tracks.csv")
    jet = [t for t in tracks if float(t["touched_jet"]) == 1.0]
    if not jet:
        return None, {}
    main = max(jet, key=lambda t: float(t["max_equivalent_diameter"]))["track"]
    detached, diameter = None, {}
    for r in rows(run / "bubbles.csv"):
        if r["track"] != main:
            continue
        t = round(float(r["time"]), 6)
        diameter[t] = float(r["equivalent_diameter"])
        if detached is None and t > 0.05 and float(r["touches_jet"]) == 0.0:
            detached = t
    return detached, diameter


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    args = parser.parse_args()
    for run in args.runs:
        detached, diameter = jet_bubble(run)
        snaps = json.load(open(run / "analysis.json"))["bubbles"]["per_snapshot"]
        at = {round(s["time"], 6): s["fine"] for s in snaps}
        late = [s["fine"]["others"] for s in snaps if 0.15 - 1e-9 <= s["time"] <= 0.2 + 1e-9]
        largest = at.get(0.2, {}).get("main")
        p = [float(r["p_bottom"]) for r in rows(run / "probes.csv")]
        jet = ", ".join(f"{diameter[t] * 1e3:.0f}" if t in diameter else "-" for t in (0.05, 0.1, 0.15))
        big = f"{largest['equivalent_diameter'] * 1e3:.0f} mm at y = {largest['y'] * 1e3:.0f} mm" if largest else "-"
        print(f"{run}: jet bubble {jet} mm at 0.05, 0.1, 0.15 s, detached at {detached} s; "
              f"largest void at 0.2 s {big}; voids at t = 0: {at[0.0]['bubbles'] if 0.0 in at else '-'}; "
              f"satellites 0.15-0.2 s: {statistics.mean(late):.1f}; "
              f"p_bottom {statistics.mean(p):.0f} +- {statistics.pstdev(p):.0f} Pa")


if __name__ == "__main__":
    main()
