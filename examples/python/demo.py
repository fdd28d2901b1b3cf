#!/usr/bin/env python3
"""The built-in demo (`grainhodge run --out demo`) from Python, stage by stage, with arrays between
the stages: specimen -> plane strain test -> HHD of a snapshot -> vortices -> analysis -> a figure.

    python3 examples/python/demo.py [OUT]        # default runs/python_demo; about 2 minutes on one core

The same files as the CLI's walk-through are written under OUT (specimen/, run/, hhd/, vortices/).
"""
import sys
import tomllib
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import grainhodge as gh

root = Path(__file__).resolve().parents[2]
out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/python_demo")

# 1. The specimen of examples/specimen_small.toml (about 2 700 spheres at sigma_c = 200 kPa).
spec = gh.specimen(root / "examples" / "specimen_small.toml", out=out / "specimen", force=True, quiet=False)
print(f"specimen: {len(spec['radii'])} spheres, e0 = {spec['e0']:.4f}, Z = {spec['coordination']:.2f}")

# 2. The plane strain test of examples/plane_strain_small.toml, as a dict whose specimen is ours.
with open(root / "examples" / "plane_strain_small.toml", "rb") as f:
    scenario = tomllib.load(f)
scenario["specimen"]["packing"] = str(out / "specimen" / "specimen.csv")
test = gh.CompressionTest(scenario, out / "run", force=True)


def progress(t):
    s = t.time_series()
    print(f"  eps1 = {100 * t.strain:5.2f} %  phi = {s['phi_deg'][-1]:5.2f} deg  "
          f"eps_v = {100 * s['epsv'][-1]:+.2f} %  mean |F| = {np.linalg.norm(t.engine.forces, axis=1).mean():.3g} N")


summary = test.run(every=0.01, callback=progress)
print(f"test: peak phi {summary['peak_phi_deg']:.2f} deg at eps1 = {100 * summary['peak_eps1']:.2f} %")

# 3. The HHD of the increments at eps1 = 3 % (padding sized for a 2 cm specimen, as in the README).
snap = test.snapshot("eps_0.0300")
points = np.stack([snap["x"], snap["y"], snap["z"]], 1)
increments = np.stack([snap["dx"], snap["dy"], snap["dz"]], 1)
h = gh.hhd(points, increments, virtual_distance=0.01, virtual_spacing=0.002, virtual_radius=0.04)
h.write(out / "hhd" / "eps_0.0300", cells="specimen")
print(f"hhd: {len(h.points)} nodes ({int(h.virtual.sum())} virtual), {len(h.cells)} cells")

# 4. Vortices of v_z on the paper's three sections.
v = gh.vortices(h, out=out / "vortices" / "eps_0.0300")
for z in np.unique(v["extrema"]["section_z"]):
    kinds = v["extrema"]["kind"][v["extrema"]["section_z"] == z]
    print(f"vortices: z = {1e3 * z:.1f} mm: {np.sum(kinds == 'right')} right-handed, {np.sum(kinds == 'left')} left-handed")

# 5. The analysis of the run (maps, shear zone, precursor), as `grainhodge analyze`.
a = gh.analyze(out / "run", vortices=out / "vortices")
print(f"analysis: {a['snapshots']} snapshots analysed -> {out / 'run' / 'analysis'}")

# 6. A figure: the test's curves and the mid-section's v_z with its vortex centres.
ts = test.time_series()
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
ax1.plot(100 * ts["eps1"], ts["phi_deg"], label="phi [deg]")
ax1.plot(100 * ts["eps1"], 100 * ts["epsv"] * 10, label="eps_v x 10 [%]")
ax1.set_xlabel("eps1 [%]")
ax1.legend()
mid = v["maps"][len(v["maps"]) // 2]
ny, nx = mid["values"].shape
ax2.imshow(mid["values"], origin="lower", extent=[mid["x0"], mid["x0"] + nx * mid["spacing"], mid["y0"], mid["y0"] + ny * mid["spacing"]])
e = v["extrema"]
sel = e["section_z"] == mid["z"]
ax2.scatter(e["x"][sel], e["y"][sel], c=np.where(e["kind"][sel] == "right", "w", "k"), s=20)
ax2.set_title(f"v_z at z = {1e3 * mid['z']:.1f} mm, eps1 = 3 %")
fig.tight_layout()
fig.savefig(out / "demo.png", dpi=120)
print(f"figure: {out / 'demo.png'}")
