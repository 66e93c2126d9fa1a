#!/usr/bin/env python3
"""Instructions per collision of the engine's dense-disk benchmarks, by particle count.

Wall time per collision grows with the number of particles (issue 3's scaling; docs/performance.md);
this separates the work from the wait. Each case of bench_engine runs twice under valgrind's
cachegrind (instruction counts only), a short and a longer timed part after the same set-up and
warm-up, and the difference of the instruction counts over the difference of the collisions is the
instructions per collision, per-step work (list builds, sweep, load and write-back) included.
Instruction counts do not depend on the machine's load or its caches, so a flat column means that
what grows with N is the cost of memory, not the work.

valgrind 3.19 (Debian 12) cannot run AVX-512 code, so bench_engine must come from a build without it,
for example the AVX2 code paths of the native build:

  cmake -S . -B build/portable -G Ninja -DCMAKE_BUILD_TYPE=Release -DHSDPM_NATIVE=OFF \\
        -DCMAKE_CXX_FLAGS=-march=x86-64-v3
  cmake --build build/portable --target bench_engine
  bench/instructions_per_collision.py --bench build/portable/bin/bench_engine

A million disks take about 10 minutes under cachegrind; --cases picks fewer.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys

# bench_engine's dense-disk cases (name -> particles requested), elastic, as in its scaling curve.
CASES = {
    "BM_DenseDisks_scaling/1000/100": 1000,
    "BM_DenseDisks/2400/100": 2400,
    "BM_DenseDisks_scaling/10000/100": 10000,
    "BM_DenseDisks_scaling/100000/100": 100000,
    "BM_DenseDisks_scaling/1000000/100": 1000000,
}


def run_once(bench, case, per_particle):
    """(instructions, collisions) of one run of `case` timing `per_particle` collisions per particle."""
    env = dict(os.environ, HSDPM_BENCH_COLLISIONS_PER_PARTICLE=repr(per_particle))
    cmd = ["valgrind", "--tool=cachegrind", "--cache-sim=no", "--cachegrind-out-file=/dev/null",
           bench, "--benchmark_filter=^" + re.escape(case) + "/", "--benchmark_format=json"]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit("instructions_per_collision: %s failed (exit %d):\n%s" % (" ".join(cmd), done.returncode,
                                                                         done.stderr[-2000:]))
    refs = re.search(r"I\s+refs:\s+([\d,]+)", done.stderr)
    if refs is None:
        sys.exit("instructions_per_collision: no instruction count in valgrind's output for " + case)
    runs = json.loads(done.stdout)["benchmarks"]
    if len(runs) != 1:
        sys.exit("instructions_per_collision: --benchmark_filter matched %d cases for %s" % (len(runs), case))
    return int(refs.group(1).replace(",", "")), runs[0]["collisions"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bench", required=True, help="bench_engine built without AVX-512 (see above)")
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES), metavar="CASE",
                        help="bench_engine cases (default: all of %s)" % ", ".join(CASES))
    args = parser.parse_args()
    if shutil.which("valgrind") is None:
        sys.exit("instructions_per_collision: valgrind is not installed (apt-get install valgrind)")
    if not os.access(args.bench, os.X_OK):
        sys.exit("instructions_per_collision: --bench %s is not an executable" % args.bench)
    print("%-36s %12s %12s %14s" % ("case", "collisions", "instructions", "per collision"))
    for case in args.cases:
        n = CASES[case]
        # At least 1e5 collisions between the two runs, so that the whole steps at the ends (a step
        # of the small beds has some 500 collisions) weigh little.
        short = max(0.5, 1e5 / n)
        longer = short + max(1.0, 2e5 / n)
        ir_short, c_short = run_once(args.bench, case, short)
        ir_long, c_long = run_once(args.bench, case, longer)
        collisions = c_long - c_short
        if collisions <= 0:
            sys.exit("instructions_per_collision: the longer run of %s had no more collisions" % case)
        print("%-36s %12.0f %12d %14.0f" % (case, collisions, ir_long - ir_short, (ir_long - ir_short) / collisions),
              flush=True)


if __name__ == "__main__":
    main()
