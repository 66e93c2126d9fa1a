#!/usr/bin/env python3
"""Plots and statistics of an hsdpm run directory (probes.csv, energy.csv).

  hsdpm_plot.py probes RUN_DIR [--column NAME]... [--start T] [--out FILE.png]
  hsdpm_plot.py energy RUN_DIR [--out FILE.png]
  hsdpm_plot.py compare RUN_DIR RUN_DIR... --column NAME [--start T] [--out FILE.png]
  hsdpm_plot.py particles FILE.csv [--width W --height H] [--out FILE.png]

`probes` plots the probe series over time and prints, per column, the mean, the standard deviation,
the range and the dominant frequency (the largest peak of the periodogram of the series after
--start, mean removed) - the numbers by which the paper compares the slugging beds. `compare`
overlays one probe of several runs (e.g. the four size-distribution widths). `energy` plots the
kinetic energies, the granular temperature and the collision rates of energy.csv. `particles` draws
a particle file (x, y, d, ... as settled.csv or a placement file) to scale, coloured by diameter:
the bed's bubbles are the holes in it. Without --out the
figure is written as <RUN_DIR>/<command>.png. Needs numpy and matplotlib (Debian: python3-numpy,
python3-matplotlib).
"""
import argparse
import os
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")  # files only: runs on machines without a display
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    """Columns of an hsdpm CSV file (a header row of names, then numbers) as a dict of arrays."""
    if not os.path.isfile(path):
        sys.exit(f"hsdpm_plot: {path}: no such file (is this an hsdpm run directory?)")
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[0] == 0:
        sys.exit(f"hsdpm_plot: {path}: no data rows")
    if data.shape[1] != len(header):
        sys.exit(f"hsdpm_plot: {path}: {data.shape[1]} values per row, header names {len(header)}")
    return {name: data[:, k] for k, name in enumerate(header)}


def series_stats(t, y):
    """Mean, standard deviation, min, max and dominant frequency [Hz] of a uniformly sampled series."""
    stats = {"mean": float(np.mean(y)), "std": float(np.std(y)), "min": float(np.min(y)),
             "max": float(np.max(y)), "dominant_frequency": float("nan")}
    if len(t) >= 8:
        dt = float(np.median(np.diff(t)))
        power = np.abs(np.fft.rfft(y - np.mean(y))) ** 2
        freq = np.fft.rfftfreq(len(y), dt)
        if len(power) > 1 and np.max(power[1:]) > 1e-20 * max(1.0, float(np.sum(y * y))):
            stats["dominant_frequency"] = float(freq[1 + int(np.argmax(power[1:]))])
    return stats


def pick_columns(columns, wanted, path):
    names = [c for c in columns if c != "time"]
    if not wanted:
        return names
    for w in wanted:
        if w not in columns:
            sys.exit(f"hsdpm_plot: {path}: no column '{w}' (columns: {', '.join(names)})")
    return wanted


def window(cols, start):
    keep = cols["time"] >= start
    if not np.any(keep):
        sys.exit(f"hsdpm_plot: no rows at or after --start {start} s")
    return keep


def label_of(name):
    if name.startswith("p") or "pressure" in name:
        return f"{name} [Pa]"
    return name


def cmd_probes(args):
    path = os.path.join(args.run_dir, "probes.csv")
    cols = read_csv(path)
    names = pick_columns(cols, args.column, path)
    keep = window(cols, args.start)
    t = cols["time"][keep]
    fig, axes = plt.subplots(len(names), 1, sharex=True, figsize=(8, 2.2 * len(names) + 0.6),
                             squeeze=False)
    print(f"{'probe':<20} {'mean':>12} {'std':>12} {'min':>12} {'max':>12} {'f_dom [Hz]':>11}")
    for ax, name in zip(axes[:, 0], names):
        y = cols[name][keep]
        s = series_stats(t, y)
        print(f"{name:<20} {s['mean']:12.5g} {s['std']:12.5g} {s['min']:12.5g} {s['max']:12.5g} "
              f"{s['dominant_frequency']:11.4g}")
        ax.plot(t, y, lw=0.8)
        ax.set_ylabel(label_of(name))
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(os.path.basename(os.path.normpath(args.run_dir)))
    save(fig, args, "probes")


def cmd_compare(args):
    fig, ax = plt.subplots(figsize=(8, 3.5))
    print(f"{'run':<30} {'mean':>12} {'std':>12} {'f_dom [Hz]':>11}")
    for run in args.run_dirs:
        path = os.path.join(run, "probes.csv")
        cols = read_csv(path)
        pick_columns(cols, [args.column], path)
        keep = window(cols, args.start)
        t, y = cols["time"][keep], cols[args.column][keep]
        s = series_stats(t, y)
        name = os.path.basename(os.path.normpath(run))
        print(f"{name:<30} {s['mean']:12.5g} {s['std']:12.5g} {s['dominant_frequency']:11.4g}")
        ax.plot(t, y, lw=0.8, label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(label_of(args.column))
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    args.run_dir = args.run_dirs[0]
    save(fig, args, "compare")


def cmd_energy(args):
    path = os.path.join(args.run_dir, "energy.csv")
    cols = read_csv(path)
    t = cols["time"]
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
    axes[0].plot(t, cols["kinetic_translational"], label="translational")
    axes[0].plot(t, cols["kinetic_rotational"], label="rotational")
    axes[0].set_ylabel("kinetic energy [J]")
    axes[0].legend(fontsize="small")
    axes[1].plot(t, cols["granular_temperature"])
    axes[1].set_ylabel("granular temp. [m²/s²]")
    if len(t) > 1:
        dt = np.diff(t)
        for key, lab in (("collisions_particle_particle", "particle-particle"),
                         ("collisions_particle_wall", "particle-wall")):
            axes[2].plot(t[1:], np.diff(cols[key]) / dt, label=lab)
        axes[2].legend(fontsize="small")
    axes[2].set_ylabel("collisions / s")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(os.path.basename(os.path.normpath(args.run_dir)))
    save(fig, args, "energy")


def cmd_particles(args):
    cols = read_csv(args.file)
    for key in ("x", "y", "d"):
        if key not in cols:
            sys.exit(f"hsdpm_plot: {args.file}: no column '{key}' (a particle file has x, y, d)")
    from matplotlib.collections import EllipseCollection
    x, y, d = cols["x"], cols["y"], cols["d"]
    width = args.width or float(np.max(x + d / 2))
    height = args.height or float(np.max(y + d / 2))
    fig, ax = plt.subplots(figsize=(6 * width / max(width, height) + 1.5, 6 * height / max(width, height)))
    discs = EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=np.c_[x, y],
                              offset_transform=ax.transData, array=d * 1e3, cmap="viridis")
    ax.add_collection(discs)
    if np.ptp(d) > 0:
        fig.colorbar(discs, ax=ax, label="diameter [mm]")
    ax.set_xlim(0, width)
    ax.set_ylim(0, height)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{os.path.basename(args.file)}: {len(d)} particles")
    args.run_dir = os.path.dirname(os.path.abspath(args.file))
    if not args.out:
        args.out = os.path.splitext(args.file)[0] + ".png"
    save(fig, args, "particles")


def save(fig, args, what):
    out = args.out or os.path.join(args.run_dir, f"{what}.png")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"hsdpm_plot: wrote {out}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("probes", help="probe series and their statistics")
    p.add_argument("run_dir")
    p.add_argument("--column", action="append", help="a probe name (repeatable; default: all)")
    p.add_argument("--start", type=float, default=0.0, help="ignore rows before this time [s]")
    p.add_argument("--out")
    p.set_defaults(func=cmd_probes)
    c = sub.add_parser("compare", help="one probe of several runs")
    c.add_argument("run_dirs", nargs="+")
    c.add_argument("--column", required=True)
    c.add_argument("--start", type=float, default=0.0)
    c.add_argument("--out")
    c.set_defaults(func=cmd_compare)
    e = sub.add_parser("energy", help="energies and collision rates")
    e.add_argument("run_dir")
    e.add_argument("--out")
    e.set_defaults(func=cmd_energy)
    q = sub.add_parser("particles", help="a particle file drawn to scale")
    q.add_argument("file")
    q.add_argument("--width", type=float, help="domain width [m] (default: from the particles)")
    q.add_argument("--height", type=float, help="domain height [m] (default: from the particles)")
    q.add_argument("--out")
    q.set_defaults(func=cmd_particles)
    args = parser.parse_args(argv)
    args.func(args)


if __name__ == "__main__":
    main()
