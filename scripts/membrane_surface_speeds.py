#!/usr/bin/env python3
"""How fast the membrane moves its surface grains (issue 20, docs/validation.md "The membrane's
loose surface grains"): the same test with [membrane] loose_grains = "pushed" (the default) and
"guided", each run through the Python module to STRAIN, sampled every 0.0005 of ε1. For each
variant: the speeds of the grains the membrane loads at a sample, pooled over the samples
(median, 99th and 99.9th percentiles, maximum), the same for the other grains, the samples at
which some loaded grain moves faster than four times the plate speed, and the peak φ.

    /usr/bin/python3 scripts/membrane_surface_speeds.py [SCENARIO=examples/plane_strain_small.toml] [STRAIN=0.10] [OUT=runs/membrane_speeds]

The scenario's packing path is taken relative to the scenario file, as the CLI does. The two
variants run at the same time, one thread each.
"""
import multiprocessing
import sys
import tomllib
from pathlib import Path

import numpy as np

root = Path(__file__).resolve().parents[1]
scenario_file = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "examples" / "plane_strain_small.toml"
strain = float(sys.argv[2]) if len(sys.argv) > 2 else 0.10
out = Path(sys.argv[3]) if len(sys.argv) > 3 else root / "runs" / "membrane_speeds"


def run(mode):
    import grainhodge as gh
    sc = tomllib.loads(scenario_file.read_text())
    packing = Path(sc["specimen"]["packing"])
    sc["specimen"]["packing"] = str(packing if packing.is_absolute() else (scenario_file.parent / packing).resolve())
    sc.setdefault("membrane", {})["loose_grains"] = mode
    test = gh.CompressionTest(sc, out=str(out / mode), threads=1, force=True)
    loaded_speeds, other_speeds = [], []

    def sample(t):
        e = t.engine
        loaded = np.linalg.norm(np.asarray(e.external_forces), axis=1) > 0
        speed = np.linalg.norm(np.asarray(e.velocities), axis=1)
        loaded_speeds.append(speed[loaded])
        other_speeds.append(speed[~loaded])

    test.run(until_strain=strain, every=0.0005, callback=sample)
    s = test.summary()
    fast = sum(1 for v in loaded_speeds if v.size and v.max() > 4 * s["plate_speed"])
    stats = lambda v: [np.median(v), np.percentile(v, 99), np.percentile(v, 99.9), v.max()]
    return mode, stats(np.concatenate(loaded_speeds)), stats(np.concatenate(other_speeds)), fast, len(loaded_speeds), s


if __name__ == "__main__":
    with multiprocessing.Pool(2) as pool:
        results = pool.map(run, ["pushed", "guided"])
    plate = results[0][5]["plate_speed"]
    print(f"{scenario_file.name} to ε1 = {strain}; plate speed {plate:.3f} m/s; speeds in m/s (median / p99 / p99.9 / max)\n")
    print("| loose_grains | grains the membrane loads | the other grains | samples with a loaded grain > 4 × plate speed | peak φ |")
    print("|---|---|---|---|---|")
    for mode, loaded, other, fast, n, s in results:
        f = lambda v: " / ".join(f"{x:.2f}" for x in v)
        print(f"| {mode} | {f(loaded)} | {f(other)} | {fast} of {n} | {s['peak_phi_deg']:.2f}° at {100 * s['peak_eps1']:.1f} % |")
