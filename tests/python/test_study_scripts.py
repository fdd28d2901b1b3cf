"""The validation study's table script (scripts/ensemble_table.py, docs/validation.md) on a small
membrane run: it runs to the end, and its rows agree with what they are computed from. (It lost a
function once and nothing noticed: scripts are code too.)"""
import json
import subprocess
import sys

import numpy as np
import pytest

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


def planted_band_maps(t=0.02, angle_deg=60.0, step=0.00025):
    """Void-ratio and rotation maps of a 40 × 140 mm specimen with one straight band through its
    centre: e and ω fall linearly from the centre line (0.75, 50°) to the background (0.55, 10°)
    at a distance t, so the profiles' full width at half maximum is t; a few cells are NaN (outside
    the material)."""
    x, y = np.meshgrid(np.arange(0.0, 0.04, step) + step / 2, np.arange(0.0, 0.14, step) + step / 2)
    x, y = x.ravel(), y.ravel()
    a = np.radians(angle_deg)
    d = -(x - 0.02) * np.sin(a) + (y - 0.07) * np.cos(a)
    hat = np.maximum(0.0, 1.0 - np.abs(d) / t)
    e, omega = 0.55 + 0.20 * hat, 10.0 + 40.0 * hat
    e[::997] = np.nan
    zone = {"centre_x": 0.02, "centre_y": 0.07, "angle_deg": angle_deg, "thickness": t}
    return {"x": x, "y": y, "value": e}, {"x": x, "y": y, "value": omega}, zone


def test_the_band_readings_of_a_planted_band():
    """scripts/band_maps.py's readings of the band's void ratio against the planted profile's
    values, worked out by hand: within t/2 of the line e runs evenly over 0.65–0.75; the maximum
    across the band is the ridge's 0.75 at every position; ω > 25° holds for |d| < 0.625·t, where
    the mean e is 0.55 + 0.2·(1 − 0.3125) and the share with e > 0.65 is 0.5 / 0.625; outside one
    t the background 0.55; the width with ω > 25° is 1.25·t."""
    sys.path.insert(0, str(SOURCE / "scripts"))
    import band_maps

    e, omega, zone = planted_band_maps()
    r = band_maps.void_ratio_readings(e, omega, zone)
    assert np.allclose(r["band"], (0.66, 0.70, 0.74), atol=2e-3)
    assert np.isclose(r["band_mean"], 0.70, atol=1e-3)
    assert np.allclose(r["max_across"], 0.75, atol=3e-3)
    assert np.isclose(r["above_mean"], 0.55 + 0.2 * (1 - 0.3125), atol=2e-3)
    assert np.isclose(r["above_share_e_zone"], 0.8, atol=5e-3)
    assert np.allclose(r["outside"], 0.55)
    assert np.isclose(band_maps.width_above(omega, zone), 1.25 * 0.02, rtol=0.02)
    # A band of the same void ratio but half as thick reads the same maximum across it.
    e, omega, zone = planted_band_maps(t=0.01, angle_deg=-50.0)
    assert np.allclose(band_maps.void_ratio_readings(e, omega, zone)["max_across"], 0.75, atol=3e-3)
    # Maps on different cells are refused.
    with pytest.raises(ValueError, match="same cells"):
        band_maps.void_ratio_readings(e, {**omega, "x": omega["x"] + 1e-3}, zone)
