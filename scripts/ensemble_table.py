#!/usr/bin/env python3
"""The ensemble's table and figure (issue 20; scripts/ensemble_study.sh runs the tests):

    /usr/bin/python3 scripts/ensemble_table.py [OUT=runs/ensemble] [--compare]

Reads OUT/seed_*/ (specimen/specimen.json, run/summary.json, run/timeseries.csv and
run/analysis/shear_zone.csv) and writes OUT/ensemble.md — one row per quantity: each seed's value,
the mean ± the sample standard deviation, and the paper's — and OUT/ensemble.png, every seed's
φ and εv against ε1 (the paper's Fig. 2). Residual φ is the mean over ε1 = 25–30 %; the band is
the rotation map's at the last snapshot (docs/analysis.md), its void ratio read as
scripts/band_maps.py says (the paper's "maximum average void ratio" and zone criterion among them).
--compare: the folders are variants of one test, not seeds (every OUT/*/ with run/summary.json,
in name order, each column named by its label.txt when it has one); no mean ± s.d.
"""
import json
import sys
from pathlib import Path

import numpy as np

import grainhodge as gh  # the project's readers of its tables and snapshots

sys.path.insert(0, str(Path(__file__).resolve().parent))
import band_maps  # noqa: E402  the band read off the analysis maps, in the paper's terms

args = [a for a in sys.argv[1:] if a != "--compare"]
compare = "--compare" in sys.argv[1:]
out = Path(args[0]) if args else Path(__file__).resolve().parents[1] / "runs" / "ensemble"
if compare:
    seeds = sorted(p for p in out.iterdir() if (p / "run" / "summary.json").exists())
else:
    seeds = sorted((p for p in out.glob("seed_*") if (p / "run" / "summary.json").exists()), key=lambda p: int(p.name.split("_")[1]))
if not seeds:
    sys.exit(f"ensemble_table: no finished run under {out}/{'*' if compare else 'seed_*'}/run")


def label(d):
    f = d / "label.txt"
    return f.read_text().strip() if f.exists() else d.name.replace("seed_", "seed ")


def at(ts, strain, column):
    """The column at this strain; nan beyond the run's last row (a run stopped after the peak)."""
    if strain > ts["eps1"][-1] + 1e-9:
        return np.nan
    return float(np.interp(strain, ts["eps1"], ts[column]))


def phi_of(sigma1, sigma3):
    """The mobilised friction angle [°] from the principal stresses (Mohr)."""
    return np.degrees(np.arcsin((sigma1 - sigma3) / (sigma1 + sigma3)))


def crown_widths(snap):
    """Two crown-to-crown widths of a snapshot: the grains' whole lateral extent, max(x + r) −
    min(x − r), and the mean over slabs of 4·d50 in height of each slab's extent (what a stack of
    rigid wall segments touching the outermost grain at each height would measure)."""
    x, y, r = snap["x"], snap["y"], snap["r"]
    lo, hi = snap["#box"]["lo"][1], snap["#box"]["hi"][1]
    n = max(1, int(round((hi - lo) / (8 * np.median(r)))))
    slab = np.minimum(((y - lo) / (hi - lo) * n).astype(int), n - 1)
    each = [(x + r)[slab == k].max() - (x - r)[slab == k].min() for k in range(n) if (slab == k).any()]
    return (x + r).max() - (x - r).min(), float(np.mean(each))


def crown_peaks(run, ts):
    """The peak of φ (and ε1 there) with σ1 over each of crown_widths instead of the membrane's mean
    width, the time series' `width`: the paper does not say over which width σ1 is taken, and the
    membrane's envelope also reaches into the valleys between the outermost grains. The widths are
    measured at the snapshots up to ε1 = 10 % and their ratios to the mean width interpolated
    between them (runs with snapshots every 1 %: ±0.1° or so)."""
    strains, ratios = [], []
    for f in sorted((run / "snapshots").glob("eps_*.csv")):
        e = float(f.stem[4:])
        if e > min(0.10, ts["eps1"][-1]) + 1e-9:
            continue
        strains.append(e)
        ratios.append(np.array(crown_widths(gh.read_snapshot(str(f)))) / at(ts, e, "width"))
    if len(strains) < 2:
        return (np.nan, np.nan), (np.nan, np.nan)
    rows = ts["eps1"] <= strains[-1] + 1e-12
    out = []
    for j in range(2):
        ratio = np.interp(ts["eps1"][rows], strains, [q[j] for q in ratios])
        phi = phi_of(ts["sigma1"][rows] / ratio, ts["sigma3"][rows])
        k = int(np.argmax(phi))
        out.append((phi[k], 100 * ts["eps1"][rows][k]))
    return out[0], out[1]


def geometry(run, label, zone_row, sigma1, sigma3):
    """Post-peak geometry at one snapshot: the top plate's contact width (grains within 5 % of their
    radius of it), φ with σ1 over that width instead of the membrane's mean width, how far grains
    stand beyond the box of ε1 = 0, and which boundaries the band's centre line meets."""
    first = gh.read_snapshot(str(run / "snapshots" / "eps_0.0000.csv"))
    snap = gh.read_snapshot(str(run / "snapshots" / f"eps_{label}.csv"))
    lo, hi = snap["#box"]["lo"], snap["#box"]["hi"]
    x, y, r = snap["x"], snap["y"], snap["r"]
    layers = {"top": y + r > hi[1] - 0.05 * r, "bottom": y - r < lo[1] + 0.05 * r}
    span = {k: ((x - r)[m].min(), (x + r)[m].max()) for k, m in layers.items()}
    w_top = span["top"][1] - span["top"][0]
    s1_top = sigma1 * (hi[0] - lo[0]) / w_top  # the plate's force over its contact width
    phi_top = phi_of(s1_top, sigma3)
    x0, x1 = (first["x"] - first["r"]).min(), (first["x"] + first["r"]).max()
    overhang = max(0.0, x0 - (x - r).min()) + max(0.0, (x + r).max() - x1)
    ends = "–"
    if zone_row is not None:
        cx, cy, angle = zone_row["centre_x"], zone_row["centre_y"], np.radians(zone_row["angle_deg"])
        where = []
        for plate, yp in (("bottom", lo[1]), ("top", hi[1])):
            xp = cx + (yp - cy) / np.tan(angle)
            a, b = span[plate]
            where.append(f"{plate} plate" if a <= xp <= b else ("left face" if xp < a else "right face"))
        ends = " – ".join(where)
    return w_top, hi[0] - lo[0], phi_top, overhang, ends


def band_history(run, strains=(0.15, 0.20, 0.25, 0.30)):
    """The mean e of the band's cells at each strain (the band fitted at that snapshot): whether the
    band's void ratio has reached a steady, critical value."""
    zones = band_maps.zone_rows(run)
    out = []
    for strain in strains:
        z = zones.get(f"{strain:.4f}")
        if z is None:
            out.append(np.nan)
            continue
        r = band_maps.void_ratio_readings(band_maps.read_map(run, f"{strain:.4f}", "void_ratio"),
                                          band_maps.read_map(run, f"{strain:.4f}", "rotation"), z)
        out.append(r["band_mean"])
    return tuple(out)


rows = {}  # quantity -> list over seeds
curves = []
for d in seeds:
    run = d / "run"
    ts = gh.read_table(str(run / "timeseries.csv"))
    summary = json.loads((run / "summary.json").read_text())
    specimen = json.loads((d / "specimen" / "specimen.json").read_text())
    shear = ts["eps1"] > 0
    eps, phi, epsv = ts["eps1"][shear], ts["phi_deg"][shear], ts["epsv"][shear]
    k = int(np.argmax(phi))
    late = (eps >= 0.25) & (eps <= 0.30 + 1e-9)
    zone = gh.read_table(str(run / "analysis" / "shear_zone.csv"))
    last = int(np.argmax(zone["eps1"]))
    band = bool(zone["found"][last]) and bool(zone["supported"][last])
    zrow = {n: zone[n][last] for n in zone if not n.startswith("#")} if band else None
    extent, slabs = crown_peaks(run, ts)
    last_label = f"{zone['eps1'][last]:.4f}"
    if band:
        rotation = band_maps.read_map(run, last_label, "rotation")
        readings = band_maps.void_ratio_readings(band_maps.read_map(run, last_label, "void_ratio"), rotation, zrow)
    else:
        readings = {name: (np.nan,) * 3 for name in ("band", "max_across", "outside")} | {"above_mean": np.nan, "above_share_e_zone": np.nan}
    w_top, w_membrane, phi_top, overhang, ends = geometry(run, last_label, zrow, ts["sigma1"][-1], ts["sigma3"][-1])
    values = {
        "spheres": summary["spheres"],
        "e0 (between the generator's walls)": specimen["e0"],
        "Z0 of the specimen": specimen["coordination_number"],
        "peak φ [°]": phi[k],
        "ε1 at the peak [%]": 100 * eps[k],
        "peak φ [°] at ε1 [%] with σ1 over the grains' whole extent": extent,
        "peak φ [°] at ε1 [%] with σ1 over the slabs' mean extent": slabs,
        "φ at ε1 = 10 % [°]": at(ts, 0.10, "phi_deg"),
        "φ at ε1 = 20 % [°]": at(ts, 0.20, "phi_deg"),
        "residual φ, mean over 25–30 % [°]": phi[late].mean() if late.any() else np.nan,
        "εv minimum [%]": 100 * epsv.min(),
        "ε1 at the εv minimum [%]": 100 * eps[int(np.argmin(epsv))],
        "εv at 30 % [%]": 100 * at(ts, 0.30, "epsv"),
        "Z at 0 / 30 %": (ts["coordination"][0], at(ts, 0.30, "coordination")),
        "Z without rattlers at 0 / 30 %": (ts["coordination_no_rattlers"][0], at(ts, 0.30, "coordination_no_rattlers")),
        "band inclination at the last snapshot [°]": zone["inclination_deg"][last] if band else np.nan,
        "band thickness at the last snapshot [mm]": 1e3 * zone["thickness"][last] if band else np.nan,
        "band width with ω > 25° at the last snapshot [mm]": 1e3 * band_maps.width_above(rotation, zrow) if band else np.nan,
        "e in / outside the band": (zone["void_ratio_inside"][last], zone["void_ratio_outside"][last]) if band else (np.nan, np.nan),
        "e of the band's cells, 10th / 50th / 90th percentile": readings["band"],
        "e, maximum across the band, 10th / 50th / 90th percentile along it": readings["max_across"],
        "e of the cells with ω > 25°: mean / share above 0.65": (readings["above_mean"], readings["above_share_e_zone"]),
        "e outside the band, 10th / 50th / 90th percentile": readings["outside"],
        "e of the band's cells (mean) at ε1 = 15 / 20 / 25 / 30 %": band_history(run),
        "the band's centre line meets (last snapshot)": ends,
        "top plate's contact width / membrane's mean width [mm]": (1e3 * w_top, 1e3 * w_membrane),
        "φ at the end with σ1 over the top plate's contact width [°]": phi_top,
        "grains beyond the box of ε1 = 0, both sides together [mm]": 1e3 * overhang,
    }
    for q, v in values.items():
        rows.setdefault(q, []).append(v)
    curves.append((label(d), eps, phi, epsv))

paper = {
    "e0 (between the generator's walls)": "0.53",
    "Z0 of the specimen": "≈ 5",
    "peak φ [°]": "≈ 46",
    "ε1 at the peak [%]": "≈ 5",
    "residual φ, mean over 25–30 % [°]": "≈ 30",
    "Z at 0 / 30 %": "≈ 5 / 3.8",
    "band thickness at the last snapshot [mm]": "≈ 25",
    "band width with ω > 25° at the last snapshot [mm]": "≈ 25",
    "e in / outside the band": "0.70–0.80 / 0.53–0.60",
    "e, maximum across the band, 10th / 50th / 90th percentile along it": "0.70–0.80",
    "e of the cells with ω > 25°: mean / share above 0.65": "> 0.65",
    "e outside the band, 10th / 50th / 90th percentile": "0.53–0.60",
}


def fmt(x):
    if isinstance(x, str):
        return x
    if isinstance(x, tuple):
        return " / ".join(fmt(y) for y in x)
    if isinstance(x, (int, np.integer)):
        return str(x)
    return "–" if np.isnan(x) else (f"{x:.3f}" if abs(x) < 1 else f"{x:.2f}")


def stats(vals):
    if isinstance(vals[0], str):
        return "–"
    if isinstance(vals[0], tuple):
        return " / ".join(stats([v[j] for v in vals]) for j in range(len(vals[0])))
    a = np.array(vals, dtype=float)
    a = a[~np.isnan(a)]
    if a.size == 0:
        return "–"
    if a.size == 1:
        return fmt(float(a[0]))
    return f"{fmt(float(a.mean()))} ± {fmt(float(a.std(ddof=1)))}"


names = [label(d) for d in seeds]
spread = "" if compare else f" mean ± s.d. (n = {len(seeds)}) |"
md = [f"| quantity | {' | '.join(names)} |{spread} paper |",
      "|---|" + "---|" * len(seeds) + ("" if compare else "---|") + "---|"]
for q, vals in rows.items():
    s = "" if compare else f" {stats(vals) if q != 'spheres' else '–'} |"
    md.append(f"| {q} | {' | '.join(fmt(v) for v in vals)} |{s} {paper.get(q, '–')} |")
(out / "ensemble.md").write_text("\n".join(md) + "\n")
print("\n".join(md))

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
for name, eps, phi, epsv in curves:
    a1.plot(100 * eps, phi, lw=1, label=name)
    a2.plot(100 * eps, 100 * epsv, lw=1, label=name)
a1.plot([5], [46], "k*", ms=10, label="paper's peak")
a1.axhline(30, color="k", ls=":", lw=1, label="paper's residual")
a1.set(xlabel="ε1 [%]", ylabel="mobilised friction angle φ [°]", title="φ against ε1")
a2.set(xlabel="ε1 [%]", ylabel="volumetric strain εv [%] (dilation > 0)", title="εv against ε1")
for a in (a1, a2):
    a.grid(alpha=0.3)
    a.legend(fontsize=8)
fig.suptitle(f"The paper's test, {len(curves)} variants (σc = 200 kPa)" if compare else
             f"The paper's test on {len(curves)} specimens (different seeds; σc = 200 kPa, I = 1e-3)")
fig.tight_layout()
fig.savefig(out / "ensemble.png", dpi=120)
print(f"ensemble_table: {out / 'ensemble.md'}, {out / 'ensemble.png'}")
