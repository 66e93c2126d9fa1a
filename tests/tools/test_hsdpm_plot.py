#!/usr/bin/env python3
"""Test of tools/hsdpm_plot.py on a synthetic run directory whose statistics are known exactly.

A pressure series p = 1000 + 300 sin(2 pi 2.5 t) sampled every 1 ms over 2 s (five whole periods):
mean 1000 and standard deviation 300/sqrt(2) to round-off (whole periods), dominant frequency the
periodogram bin at 2.5 Hz exactly (bin width 0.5 Hz). A constant series has no dominant frequency.
"""
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

TOOL = sys.argv[1]

with tempfile.TemporaryDirectory() as run:
    t = np.arange(2000) * 1e-3
    p = 1000 + 300 * np.sin(2 * np.pi * 2.5 * t)
    np.savetxt(os.path.join(run, "probes.csv"), np.c_[t, p, 0.5 + 0 * t], delimiter=",",
               header="time,p_0.2m,eps", comments="")
    energy = np.c_[t[:11], np.linspace(1, 0, 11), np.linspace(0.1, 0, 11), np.ones(11),
                   np.arange(11) * 100, np.arange(11) * 10]
    np.savetxt(os.path.join(run, "energy.csv"), energy, delimiter=",",
               header="time,kinetic_translational,kinetic_rotational,granular_temperature,"
                      "collisions_particle_particle,collisions_particle_wall", comments="")

    out = subprocess.run([sys.executable, TOOL, "probes", run], check=True, capture_output=True,
                         text=True).stdout
    rows = {line.split()[0]: line.split()[1:] for line in out.splitlines()[1:] if line[:1].isalnum()}
    mean, std, lo, hi, f = map(float, rows["p_0.2m"])
    assert abs(mean - 1000) < 1e-9, out
    assert abs(std - 300 / math.sqrt(2)) < 5e-3, out   # printed to 5 significant digits
    assert abs(f - 2.5) < 1e-12, out
    assert math.isnan(float(rows["eps"][4])), out
    assert os.path.getsize(os.path.join(run, "probes.png")) > 0

    subprocess.run([sys.executable, TOOL, "energy", run], check=True, capture_output=True)
    assert os.path.getsize(os.path.join(run, "energy.png")) > 0
    subprocess.run([sys.executable, TOOL, "compare", run, run, "--column", "p_0.2m", "--out",
                    os.path.join(run, "c.png")], check=True, capture_output=True)

    with open(os.path.join(run, "settled.csv"), "w") as f:
        f.write("x,y,d,vx,vy,omega\n0.01,0.01,0.004,0,0,0\n0.02,0.01,0.005,0,0,0\n")
    subprocess.run([sys.executable, TOOL, "particles", os.path.join(run, "settled.csv"), "--width",
                    "0.05", "--height", "0.05"], check=True, capture_output=True)
    assert os.path.getsize(os.path.join(run, "settled.png")) > 0
    no_d = subprocess.run([sys.executable, TOOL, "particles", os.path.join(run, "probes.csv")],
                          capture_output=True, text=True)
    assert no_d.returncode != 0 and "no column 'x'" in no_d.stderr, no_d.stderr

    bad = subprocess.run([sys.executable, TOOL, "probes", run, "--column", "p_0.3m"],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "no column 'p_0.3m'" in bad.stderr, bad.stderr
print("hsdpm_plot: all checks passed")
