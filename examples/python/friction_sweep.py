#!/usr/bin/env python3
"""A parameter sweep from Python: the peak friction angle of a plane strain test against the
inter-particle friction angle, on one specimen cut from the committed 10k packing.

    python3 examples/python/friction_sweep.py [OUT]   # default runs/friction_sweep; about 2 minutes on one core

Each test is a dict (the scenario file's sections and keys) with one key changed; every run is
kept under OUT/mu_<deg>/ and the plot is OUT/peak_phi.png. The cut is only 872 spheres and the
loading fast (strain rate 5/s): a demonstration of a sweep, not a measurement of the material.
"""
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

import grainhodge as gh

root = Path(__file__).resolve().parents[2]
out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/friction_sweep")

base = {
    "specimen": {"packing": str(root / "tests" / "data" / "packing_10k.csv"),
                 "sub_box": [0.0, 0.0, 0.0, 0.0225, 0.04, 0.012]},  # about 1 000 spheres
    "test": {"type": "plane_strain", "confining_stress": 200e3, "strain_rate": 5.0, "final_strain": 0.06},
    "output": {"snapshot_strains": [0.0, 0.06], "snapshot_interval": 0.0, "paraview": False},
}
frictions = [10.0, 20.0, 30.0, 40.0]
peaks = []
for mu in frictions:
    scenario = {**base, "material": {"friction_angle_deg": mu}}
    summary = gh.CompressionTest(scenario, out / f"mu_{mu:g}", force=True).run()
    peaks.append(summary["peak_phi_deg"])
    print(f"mu = {mu:4.1f} deg: peak phi = {summary['peak_phi_deg']:.2f} deg at eps1 = {100 * summary['peak_eps1']:.2f} % "
          f"({summary['spheres']} spheres, {summary['wall_seconds']:.0f} s)")

plt.plot(frictions, peaks, "o-")
plt.xlabel("inter-particle friction angle mu [deg]")
plt.ylabel("peak mobilised friction angle phi [deg]")
plt.title("plane strain, membrane at 200 kPa")
plt.grid(True)
plt.savefig(out / "peak_phi.png", dpi=120)
print(f"plot: {out / 'peak_phi.png'}")
