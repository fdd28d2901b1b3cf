#!/usr/bin/env python3
"""The sensitivity of a compression test to the contact law's open choices (issue 20,
docs/validation.md "The law's open choices"): the same scenario with the paper's reading of each
choice (the defaults) and with each alternative alone, then with YADE's readings together, each
run through the Python module into OUT/<variant>/, and a Markdown table of the results on stdout.

    /usr/bin/python3 scripts/law_options_study.py [SCENARIO=examples/plane_strain_servo_10k.toml] [OUT=runs/law_options] [PROCESSES=2]

One thread per test (two for the noise reference "paper, 2 threads"), PROCESSES tests at a time. A variant whose folder already holds a finished
run (summary.json) is not run again.
"""
import json
import multiprocessing
import sys
import tomllib
from pathlib import Path

import numpy as np

root = Path(__file__).resolve().parents[1]
scenario_file = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "examples" / "plane_strain_servo_10k.toml"
out = Path(sys.argv[2]) if len(sys.argv) > 2 else root / "runs" / "law_options"
processes = int(sys.argv[3]) if len(sys.argv) > 3 else 2

VARIANTS = {
    "paper (defaults)": {},
    # The same test with two threads: another summation order of the forces, so another trajectory
    # of a chaotic system; its difference from the one-thread run is the spread a change must exceed.
    "paper, 2 threads": {},
    "rolling limit min(R)": {"rolling_limit_radius": "min"},
    "walls K_n = E R": {"wall_stiffness": "yade"},
    "no twisting": {"twisting": False},
    "kinematics of YADE": {"kinematics": "yade"},
    "min(R) and walls E R": {"rolling_limit_radius": "min", "wall_stiffness": "yade"},
    "YADE's readings": {"rolling_limit_radius": "min", "wall_stiffness": "yade", "kinematics": "yade"},
}


def folder(name):
    return out / name.replace(",", "").replace(" ", "_").replace("(", "").replace(")", "").replace("'", "").replace("=", "")


def run(name):
    import grainhodge as gh
    with open(scenario_file, "rb") as f:
        sc = tomllib.load(f)
    pk = Path(sc["specimen"]["packing"])
    if not pk.is_absolute():
        sc["specimen"]["packing"] = str((scenario_file.parent / pk).resolve())
    sc.setdefault("material", {}).update(VARIANTS[name])
    d = folder(name)
    if (d / "summary.json").exists():
        return name
    gh.CompressionTest(sc, d, threads=2 if "2 threads" in name else 1, force=True).run()
    return name


def row(name):
    import grainhodge as gh
    ts = gh.read_table(folder(name) / "timeseries.csv")
    e, phi, ev, z = ts["eps1"], ts["phi_deg"], ts["epsv"], ts["coordination"]
    k = int(np.argmax(phi))
    at = lambda x: phi[int(np.argmin(np.abs(e - x)))]
    tail = e >= e[-1] - 0.05
    return (f"| {name} | {phi[k]:.2f} | {100 * e[k]:.2f} | {at(0.10):.2f} | {phi[tail].mean():.2f} | "
            f"{100 * ev.min():.2f} | {100 * ev[-1]:.2f} | {z[0]:.2f} | {z[-1]:.2f} |")


if __name__ == "__main__":
    out.mkdir(parents=True, exist_ok=True)
    with multiprocessing.Pool(processes) as pool:
        for name in pool.imap_unordered(run, VARIANTS):
            print(f"finished: {name}", file=sys.stderr, flush=True)
    print(f"Scenario: {scenario_file.name}; every run to its final strain, one thread.\n")
    print("| variant | peak φ [°] | ε1 at peak [%] | φ at 10 % [°] | φ over the last 5 % [°] | min εv [%] | εv at end [%] | Z at 0 | Z at end |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in VARIANTS:
        print(row(name))
