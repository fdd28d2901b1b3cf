"""The validation study's table script (scripts/ensemble_table.py, docs/validation.md) on a small
membrane run: it runs to the end, and its rows agree with what they are computed from. (It lost a
function once and nothing noticed: scripts are code too.)"""
import json
import subprocess
import sys

import numpy as np

import grainhodge as gh
from conftest import PACKING_10K, SOURCE, cli


def table_rows(md):
    """The markdown table as {first cell: the other cells}, the header row included."""
    rows = {}
    for line in md.splitlines():
        if line.startswith("|---"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        rows[cells[0]] = cells[1:]
    return rows


def test_the_ensemble_table_of_a_small_run(tmp):
    variant = tmp / "study" / "a"
    (variant / "specimen").mkdir(parents=True)
    # The table reads the specimen's e0 and Z0 from the generator's summary; a cut packing has
    # none, so the two values are given here and must come through unchanged.
    (variant / "specimen" / "specimen.json").write_text(json.dumps({"e0": 0.6123, "coordination_number": 4.321}))
    (variant / "label.txt").write_text("small cut\n")
    sc = {
        "specimen": {"packing": str(PACKING_10K), "sub_box": [0.0, 0.0, 0.0, 0.0225, 0.04, 0.012]},
        "test": {"strain_rate": 20.0, "final_strain": 0.02},
        "consolidation": {"frictionless": False, "stress_tolerance": 0.05, "unbalanced": 0.05},
        "output": {"interval_strain": 0.0005, "snapshot_strains": [0.0, 0.01, 0.02], "snapshot_interval": 0.0,
                   "increment_window": 0.004, "checkpoint_seconds": 0.0},
    }
    (tmp / "s.toml").write_text(gh.to_toml(sc))
    run = variant / "run"
    cli("run", tmp / "s.toml", "--out", run)
    cli("analyze", run, "--slice-thickness", 0.006)  # the cut is 12 mm deep, less than 5·d50
    r = subprocess.run([sys.executable, str(SOURCE / "scripts" / "ensemble_table.py"), str(tmp / "study"), "--compare"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp / "study" / "ensemble.png").stat().st_size > 0
    rows = table_rows((tmp / "study" / "ensemble.md").read_text())
    assert rows["quantity"][0] == "small cut"
    assert rows["e0 (between the generator's walls)"][0] == "0.612"
    assert rows["Z0 of the specimen"][0] == "4.32"

    ts = gh.read_table(str(run / "timeseries.csv"))
    shear = ts["eps1"] > 0
    peak = float(ts["phi_deg"][shear].max())
    assert float(rows["peak φ [°]"][0]) == round(peak, 2)
    # σ1 over a crown-to-crown width, never narrower than the membrane's mean width (which reaches
    # into the valleys between the outermost grains), gives a lower φ at every row.
    for row in ("peak φ [°] at ε1 [%] with σ1 over the grains' whole extent", "peak φ [°] at ε1 [%] with σ1 over the slabs' mean extent"):
        phi, strain = (float(v) for v in rows[row][0].split(" / "))
        assert 0 < phi < peak, row
        assert 0 < strain <= 2.0, row
    whole = float(rows["peak φ [°] at ε1 [%] with σ1 over the grains' whole extent"][0].split(" / ")[0])
    slabs = float(rows["peak φ [°] at ε1 [%] with σ1 over the slabs' mean extent"][0].split(" / ")[0])
    assert whole <= slabs  # the whole extent is at least each slab's
    # The run stops at 2 %: nothing is reported at 10, 20 or 30 %.
    for row in ("φ at ε1 = 10 % [°]", "φ at ε1 = 20 % [°]", "residual φ, mean over 25–30 % [°]", "εv at 30 % [%]"):
        assert rows[row][0] == "–", row
    assert np.isclose(float(rows["εv minimum [%]"][0]), round(100 * float(ts["epsv"][shear].min()), 3), atol=1e-3)
