#!/usr/bin/env python3
"""The shear band read off `grainhodge analyze`'s maps in the paper's terms (issue 20;
docs/validation.md, "The band's void ratio"):

    /usr/bin/python3 scripts/band_maps.py RUN [RUN ...] [--strains 0.10,0.15,0.20,0.25,0.30]

RUN is a run folder after `grainhodge analyze` (its analysis/shear_zone.csv and analysis/maps/).
For each RUN and each strain whose snapshot has a supported band (the band fitted to that
snapshot's rotation map), one row of the band's width and void ratio, each read the ways the
paper's words allow (section 3 of the paper: the zone is where "e > 0.65 and ω > 25°"; "the
maximum average void ratio was 0.70–0.80 in the shear zone and 0.53–0.60 outside"; the averages
are the maps' 5·d50 cells):

- `band`: the cells within half the band's thickness (the FWHM of the rotation profile) of its
  fitted centre line: 10th / 50th / 90th percentile of e;
- `max across`: at each position along the band (bins one map step long) where the centre line
  crosses the mapped material, the highest e of the cells within one thickness of the line, i.e.
  the maximum of the averaged void ratio across the band there: 10th / 50th / 90th percentile over
  the positions;
- `ω > 25°`: the cells whose rotation exceeds the paper's threshold: their mean e and the share
  of them with e > 0.65;
- `outside`: cells farther than one thickness from the centre line: 10th / 50th / 90th percentile.

scripts/ensemble_table.py takes its band rows from the functions here.
"""
import sys
from pathlib import Path

import numpy as np

import grainhodge as gh  # the project's readers of its tables


def zone_rows(run):
    """{snapshot label: the shear zone's row} for the snapshots with a supported band."""
    zone = gh.read_table(str(Path(run) / "analysis" / "shear_zone.csv"))
    rows = {}
    for k in range(len(zone["eps1"])):
        if zone["found"][k] and zone["supported"][k]:
            rows[f"{zone['eps1'][k]:.4f}"] = {n: zone[n][k] for n in zone if not n.startswith("#")}
    return rows


def read_map(run, label, quantity):
    return gh.read_table(str(Path(run) / "analysis" / "maps" / f"eps_{label}_{quantity}.csv"))


def across_and_along(m, zone_row):
    """Each map cell's signed distance from the band's centre line and its position along it [m]."""
    a = np.radians(zone_row["angle_deg"])
    dx, dy = m["x"] - zone_row["centre_x"], m["y"] - zone_row["centre_y"]
    return -dx * np.sin(a) + dy * np.cos(a), dx * np.cos(a) + dy * np.sin(a)


def width_above(rotation, zone_row, threshold_deg=25.0, step=0.00125):
    """The band's width by the paper's rotation threshold: across the fitted centre line, in bins
    of `step` of signed distance, the fraction of the rotation map's cells with ω above the
    threshold, summed times the bin width (the FWHM of the thickness measures the core; the
    paper's Fig. 3 shades ω > 25°)."""
    d, _ = across_and_along(rotation, zone_row)
    bins = np.round(d / step).astype(int)
    return step * sum(float((np.abs(rotation["value"][bins == b]) > threshold_deg).mean()) for b in np.unique(bins))


def void_ratio_readings(void_ratio, rotation, zone_row, threshold_deg=25.0, e_zone=0.65, min_cells=3):
    """The band's void ratio read four ways (the module's docstring); percentiles are 10 / 50 / 90."""
    if not (np.allclose(void_ratio["x"], rotation["x"]) and np.allclose(void_ratio["y"], rotation["y"])):
        raise ValueError("the void-ratio and rotation maps are not on the same cells")
    e, omega = void_ratio["value"], np.abs(rotation["value"])
    ok = np.isfinite(e) & np.isfinite(omega)
    d, s = across_and_along(void_ratio, zone_row)
    t = zone_row["thickness"]
    xs = np.unique(void_ratio["x"])
    step = float(np.min(np.diff(xs))) if xs.size > 1 else t
    band, near, outside = ok & (np.abs(d) < t / 2), ok & (np.abs(d) < t), ok & (np.abs(d) > t)
    position = np.round(s / step).astype(int)
    # Positions where the centre line itself crosses the mapped material (a cell within one step of
    # it): beyond the specimen's faces a strip along the line still holds cells, none on the ridge.
    on_line = set(position[ok & (np.abs(d) <= step)].tolist())
    maxima = [e[near & (position == p)].max() for p in np.unique(position[near])
              if p in on_line and (near & (position == p)).sum() >= min_cells]
    above = ok & (omega > threshold_deg)

    def pct(x):
        return tuple(float(v) for v in np.percentile(x, [10, 50, 90])) if len(x) else (np.nan,) * 3

    return {
        "band": pct(e[band]),
        "band_mean": float(e[band].mean()) if band.any() else np.nan,
        "max_across": pct(maxima),
        "above_mean": float(e[above].mean()) if above.any() else np.nan,
        "above_share_e_zone": float((e[above] > e_zone).mean()) if above.any() else np.nan,
        "outside": pct(e[outside]),
    }


def main(argv):
    strains = [0.10, 0.15, 0.20, 0.25, 0.30]
    runs = []
    it = iter(argv)
    for a in it:
        if a == "--strains":
            strains = [float(v) for v in next(it).split(",")]
        else:
            runs.append(Path(a))
    if not runs:
        sys.exit(__doc__)
    print("| run | ε1 [%] | thickness / width ω > 25° [mm] | e in the band (10/50/90 %) | e max across the band (10/50/90 %) "
          "| ω > 25°: mean e, share e > 0.65 | e outside (10/50/90 %) |")
    print("|---|---|---|---|---|---|---|")
    for run in runs:
        if not (run / "analysis" / "shear_zone.csv").exists():
            sys.exit(f"band_maps: {run} has no analysis/shear_zone.csv (run `grainhodge analyze {run}` first)")
        rows = zone_rows(run)
        for strain in strains:
            label = f"{strain:.4f}"
            if label not in rows:
                print(f"| {run} | {100 * strain:.0f} | no supported band | | | | |")
                continue
            z = rows[label]
            e, w = read_map(run, label, "void_ratio"), read_map(run, label, "rotation")
            r = void_ratio_readings(e, w, z)
            f3 = lambda t: " / ".join(f"{v:.3f}" for v in t)  # noqa: E731
            print(f"| {run} | {100 * strain:.0f} | {1e3 * z['thickness']:.1f} / {1e3 * width_above(w, z):.1f} | {f3(r['band'])} "
                  f"| {f3(r['max_across'])} | {r['above_mean']:.3f}, {r['above_share_e_zone']:.2f} | {f3(r['outside'])} |")


if __name__ == "__main__":
    main(sys.argv[1:])
