#!/usr/bin/env python3
"""The sensitivity of a compression test to one set of choices (issue 20): the same scenario in
several variants, each run through the Python module into OUT/<variant>/, and a Markdown table
of the results on stdout. STUDY is
  law       the contact law's open choices (docs/validation.md "The law's open choices"): the
            paper's reading of each (the defaults), each alternative alone and YADE's together
            (the spread a change must exceed is the ensemble's, docs/validation.md "Ensemble": a
            run with two threads was the noise reference until 2026-12-18, when the sums became
            independent of the thread count and it became the same bits);
  inertial  quasi-static convergence (docs/validation.md "Quasi-static convergence"): the
            inertial number I = 1e-3, 5e-4 and 2.5e-4 instead of the scenario's loading rate.

    /usr/bin/python3 scripts/sensitivity_study.py STUDY [SCENARIO=examples/plane_strain_servo_10k.toml] [OUT=runs/<STUDY>] [PROCESSES=2]

One thread per test, PROCESSES tests at a time. A variant whose folder already holds a finished
run (summary.json) is not run again.
"""
import json
import multiprocessing
import sys
import tomllib
from pathlib import Path

import numpy as np

root = Path(__file__).resolve().parents[1]
if len(sys.argv) < 2 or sys.argv[1] not in ("law", "inertial"):
    sys.exit(__doc__)
study = sys.argv[1]
scenario_file = Path(sys.argv[2]) if len(sys.argv) > 2 else root / "examples" / "plane_strain_servo_10k.toml"
out = Path(sys.argv[3]) if len(sys.argv) > 3 else root / "runs" / ("law_options" if study == "law" else "inertial")
processes = int(sys.argv[4]) if len(sys.argv) > 4 else 2

# Each variant: the keys it sets, per section (a loading key replaces the scenario's own).
STUDIES = {
    "law": {
        "paper (defaults)": {},
        "rolling limit min(R)": {"material": {"rolling_limit_radius": "min"}},
        "walls K_n = E R": {"material": {"wall_stiffness": "yade"}},
        "no twisting": {"material": {"twisting": False}},
        "kinematics of YADE": {"material": {"kinematics": "yade"}},
        "min(R) and walls E R": {"material": {"rolling_limit_radius": "min", "wall_stiffness": "yade"}},
        "YADE's readings": {"material": {"rolling_limit_radius": "min", "wall_stiffness": "yade", "kinematics": "yade"}},
        # The twist part in a spring of its own with the rolling spring's constants: only the
        # limits are separate (|M_bend| ≤ η·r·F_n and |M_twist| ≤ η·r·F_n instead of |M| ≤ η·r·F_n).
        "twisting spring (alpha_tw = beta, eta_tw = eta)": {"material": {"twisting_stiffness": 0.7, "twisting_limit": 0.4}},
    },
    "inertial": {
        "I = 1e-3": {"test": {"inertial_number": 1e-3}},
        "I = 5e-4": {"test": {"inertial_number": 5e-4}},
        "I = 2.5e-4": {"test": {"inertial_number": 2.5e-4}},
    },
}
VARIANTS = STUDIES[study]


def folder(name):
    return out / name.replace(",", "").replace(" ", "_").replace("(", "").replace(")", "").replace("'", "").replace("=", "")


def run(name):
    import grainhodge as gh
    with open(scenario_file, "rb") as f:
        sc = tomllib.load(f)
    pk = Path(sc["specimen"]["packing"])
    if not pk.is_absolute():
        sc["specimen"]["packing"] = str((scenario_file.parent / pk).resolve())
    for section, keys in VARIANTS[name].items():
        if section == "test" and "inertial_number" in keys:
            sc.setdefault("test", {}).pop("strain_rate", None)  # one loading rate key only
        sc.setdefault(section, {}).update(keys)
    d = folder(name)
    if (d / "summary.json").exists():
        return name
    gh.CompressionTest(sc, d, threads=1, force=True).run()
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
    print(f"Study {study}, scenario {scenario_file.name}; every run to its final strain.\n")
    print("| variant | peak φ [°] | ε1 at peak [%] | φ at 10 % [°] | φ over the last 5 % [°] | min εv [%] | εv at end [%] | Z at 0 | Z at end |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in VARIANTS:
        print(row(name))
