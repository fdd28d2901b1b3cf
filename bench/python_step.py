#!/usr/bin/env python3
"""The Python module's calling overhead (issue 22, docs/performance.md "Python"), one thread:

  1. step(1) called n times in a Python loop against step(n) once, same engine set-up;
  2. the throughput of step(STEPS) from Python against `grainhodge bench` (the CLI) on the same
     packing, same set-up (paper material, six fixed walls at the box, dt = 0.5 R_min sqrt(rho/E),
     100 unmeasured steps first), alternating CLI / Python in ABBA order, ROUNDS rounds; medians.

    /usr/bin/python3 bench/python_step.py [ROUNDS=7] [STEPS=1000] [PACKING=tests/data/packing_10k.csv]

Needs the module on sys.path (scripts/setup.sh adds it) and the CLI at build/apps/grainhodge/grainhodge
(or $GH_CLI). Run it on an otherwise idle machine.
"""
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import grainhodge as gh

root = Path(__file__).resolve().parents[1]
rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 7
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
packing = Path(sys.argv[3]) if len(sys.argv) > 3 else root / "tests" / "data" / "packing_10k.csv"
cli = Path(os.environ.get("GH_CLI", root / "build" / "apps" / "grainhodge" / "grainhodge"))


def engine():
    p = gh.read_packing(packing)
    e = gh.Engine(p["positions"], p["radii"], gh.Material(), gh.box_walls(p["box"]["lo"], p["box"]["hi"]), damping=0.08,
                  track_energy=False, threads=1)
    e.step(100)
    return e


def python_rate():
    e = engine()
    t0 = time.perf_counter()
    e.step(steps)
    return e.size * steps / (time.perf_counter() - t0)


def cli_rate():
    r = subprocess.run([str(cli), "--threads", "1", "bench", "--packing", str(packing), "--steps", str(steps)],
                       capture_output=True, text=True, check=True)
    return float(next(l for l in r.stdout.splitlines() if l.startswith("particle-steps/s:")).split()[1])


# 1. overhead of one call: step(1) n times against step(n), alternating, ROUNDS rounds
n = 300
ratios, overheads = [], []
for k in range(rounds):
    times = {}
    for which in (("loop", "once") if k % 2 == 0 else ("once", "loop")):
        e = engine()
        t0 = time.perf_counter()
        if which == "loop":
            for _ in range(n):
                e.step(1)
        else:
            e.step(n)
        times[which] = time.perf_counter() - t0
    ratios.append(times["loop"] / times["once"])
    overheads.append((times["loop"] - times["once"]) / n)
print(f"{e.size} spheres, {n} steps: step(1) x {n} in a Python loop / step({n}): median of {rounds} rounds "
      f"{statistics.median(ratios):.4f} (range {min(ratios):.4f}-{max(ratios):.4f}), "
      f"overhead per call {statistics.median(overheads) * 1e6:.1f} us", flush=True)

# 2. throughput against the CLI
rates = {"cli": [], "python": []}
for k in range(rounds):
    for which in (("cli", "python") if k % 2 == 0 else ("python", "cli")):
        rates[which].append(cli_rate() if which == "cli" else python_rate())
        print(f"round {k + 1} {which:6s} {rates[which][-1]:.4e} particle-steps/s", flush=True)
mc, mp = statistics.median(rates["cli"]), statistics.median(rates["python"])
per_round = statistics.median(p / c for p, c in zip(rates["python"], rates["cli"]))
print(f"step({steps}) from Python / CLI bench: medians {mp:.4e} / {mc:.4e} = {mp / mc:.3f}, "
      f"median of per-round ratios {per_round:.3f} ({rounds} rounds)")
