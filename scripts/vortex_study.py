#!/usr/bin/python3
"""Summary table of scripts/vortex_study.sh: per field, window, strain and section the vortex
counts with the expected number of false vortices (from the null model), the vortex sizes, and the
precursor rows (vortex centres inside the final shear zone, enrichment, binomial p-value); first
one grid of every field and window against every strain (vortices per section, centres inside the
final zone, p; — where the folder has no decomposition), the acceptance's 3 fields × 4 windows ×
5 strains at a glance.

    /usr/bin/python3 scripts/vortex_study.py RUN_DIR/study > summary.md
"""
import csv
import json
import math
import sys
from pathlib import Path


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def median(values):
    v = sorted(values)
    if not v:
        return math.nan
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def grid(study, configs):
    """One row per field and window, one column per strain: front / mid / rear (inside of all, p)."""
    labels = sorted({p.name for c in configs for p in (c / "vortices").iterdir()})
    print("| field, window | " + " | ".join(f"ε1 = {100 * float(l[4:]):g} %" for l in labels) + " |")
    print("|---|" + "---|" * len(labels))
    for config in configs:
        pre = config / "analysis" / "precursor.csv"
        rows = {f"{float(r['eps1']):.4f}": r for r in read_csv(pre)} if pre.exists() else {}
        cells = []
        for label in labels:
            vdir = config / "vortices" / label
            if not (vdir / "summary.json").exists():
                cells.append("—")
                continue
            counts = "/".join(str(sec["right"] + sec["left"]) for sec in json.load(open(vdir / "summary.json"))["sections"])
            r = rows.get(label[4:])
            if r and r["has_vortices"] == "1":
                counts += f" ({int(float(r['vortices_inside']))} of {int(float(r['vortices']))} in, p = {float(r['p_value']):.2g})"
            cells.append(counts)
        field, _, window = config.name.rpartition("_w")
        print(f"| {field}, {'strain window' if window == '0' else window + (' step' if window == '1' else ' steps')} | " + " | ".join(cells) + " |")
    print()


def main(study):
    study = Path(study)
    print("# Vortex study\n")
    configs = sorted(p for p in study.iterdir() if (p / "vortices").is_dir())
    print("Vortices per section (front/mid/rear), centres inside the final zone, p:\n")
    grid(study, configs)
    for config in configs:
        analysis = config / "analysis" / "summary.json"
        d50 = json.load(open(analysis)).get("d50_m") if analysis.exists() else None
        print(f"## {config.name}\n")
        print("| ε1 | section z [mm] | right | left | expected false | threshold | median diameter [d50] | sized |")
        print("|---|---|---|---|---|---|---|---|")
        for label in sorted(p.name for p in (config / "vortices").iterdir()):
            vdir = config / "vortices" / label
            s = json.load(open(vdir / "summary.json"))
            rows = read_csv(vdir / "extrema.csv")
            for sec in s["sections"]:
                z = sec["z"]
                dia = [float(r["diameter"]) for r in rows
                       if abs(float(r["section_z"]) - z) < 1e-12 and r["diameter"] != "nan"]
                unit = d50 if d50 else 1.0
                med = median(dia) / unit
                print(f"| {label[4:]} | {1e3 * z:.1f} | {sec['right']} | {sec['left']} | "
                      f"{sec.get('expected_false', float('nan')):.2f} | {sec['threshold']:.3g} | "
                      f"{med:.1f} | {len(dia)} |")
        coh = []
        for label in sorted(p.name for p in (config / "vortices").iterdir()):
            c = json.load(open(config / "vortices" / label / "summary.json")).get("coherence")
            if c:
                coh.append((label, c))
        if coh:
            print("\nTemporal coherence (vortices found again in the window just before, same kind within "
                  f"{1e3 * coh[0][1]['radius_m']:.1f} mm, against {coh[0][1]['shuffles']} position shuffles):\n")
            print("| ε1 | vortices | found again | shuffled null | p-value |")
            print("|---|---|---|---|---|")
            for label, c in coh:
                print(f"| {label[4:]} | {c['vortices']} | {c['matched']} | {c['null_mean']:.2f} | {c['p_value']:.3g} |")
        gauge = []
        for label in sorted(p.name for p in (config / "vortices").iterdir()):
            for sec in json.load(open(config / "vortices" / label / "summary.json"))["sections"]:
                if "okubo_weiss_confirmed" in sec:
                    gauge.append((label, sec))
        if gauge:
            print("\nGauge-free check (cores with Okubo-Weiss W < 0 and the vorticity of their sense):\n")
            print("| ε1 | section z [mm] | vortices | confirmed | rotation-dominated share of the section |")
            print("|---|---|---|---|---|")
            for label, sec in gauge:
                print(f"| {label[4:]} | {1e3 * sec['z']:.1f} | {sec['right'] + sec['left']} | "
                      f"{sec['okubo_weiss_confirmed']} | {sec['rotation_dominated_fraction']:.2f} |")
        pre = config / "analysis" / "precursor.csv"
        if pre.exists():
            print("\nPrecursor (vortex centres of all sections against the final shear zone):\n")
            print("| ε1 | vortices | inside | area share | enrichment | p-value |")
            print("|---|---|---|---|---|---|")
            for r in read_csv(pre):
                if r["has_vortices"] == "1":
                    print(f"| {float(r['eps1']):.4f} | {int(float(r['vortices']))} | {int(float(r['vortices_inside']))} | "
                          f"{float(r['area_share']):.2f} | {float(r['enrichment']):.2f} | {float(r['p_value']):.3g} |")
        print()


if __name__ == "__main__":
    main(sys.argv[1])
