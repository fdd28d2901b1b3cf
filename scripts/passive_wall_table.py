#!/usr/bin/python3
"""The table of scripts/passive_wall_study.sh: every passive wall run's K0, K_p, where, the line of
action and the wall friction it mobilised at the peak; the plane strain tests' peak φ and Rankine's
K_p of it; and the four specimens' K_p at 100 g against Rankine's K_p of the four layers' φ.

usage: passive_wall_table.py STUDY_DIR [EXAMPLE_RUN_DIR ...]
"""
import json
import math
import os
import sys

import numpy as np

import grainhodge as gh

PASSIVE = ["smooth_100g", "smooth_100g_s2", "smooth_100g_s3", "smooth_100g_s4", "smooth_1g", "smooth_1g_i5e-4",
           "rough18_100g", "rough45_100g", "grains_100g", "smooth_floor18_100g", "grains_floor18_100g"]
PLANE_STRAIN = ["plane_strain_25kpa_s1", "plane_strain_25kpa_s2", "plane_strain_25kpa_s3", "plane_strain_25kpa_s4",
                "plane_strain_505pa_s1", "plane_strain_126kpa_s1", "plane_strain_126kpa_s2", "plane_strain_126kpa_s3",
                "plane_strain_126kpa_s4"]


def rankine(phi_deg):
    s = math.sin(math.radians(phi_deg))
    return (1 + s) / (1 - s)


def summary(run):
    path = os.path.join(run, "summary.json")
    return json.load(open(path)) if os.path.isfile(path) else None


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    study = sys.argv[1]
    print("| run | spheres | e0 | H [mm] | gravity [m/s²] | I | wall | floor friction | K0 | K_p at u/H | line of action / H | "
          "mobilised wall friction | floor's share of the push |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    kp_100g = []
    for r in [os.path.join(study, n) for n in PASSIVE] + sys.argv[2:]:
        j = summary(r)
        if j is None:
            continue
        name = os.path.basename(os.path.normpath(r))
        p = j["parameters"]["test"]
        t = gh.read_table(os.path.join(r, "timeseries.csv"))
        near = np.abs(t["u_over_h"] - j["kp_u_over_h"]) <= 0.5 * j["kp_window_u_over_h"]
        delta = math.degrees(math.atan(t["wall_shear_per_m"][near].mean() / t["wall_force_per_m"][near].mean()))
        line = t["resultant_height_over_h"][near].mean()  # over the peak's window
        # The floor's horizontal load over the wall's at the peak (runs before the column: not known).
        floor = "%.2f" % (t["floor_shear_per_m"][near].mean() / t["wall_force_per_m"][near].mean()) \
            if "floor_shear_per_m" in t else "—"
        wall = "grains" if p.get("wall") == "grains" else "plane %.0f°" % p["wall_friction_angle"]
        packing = j["parameters"]["specimen"]["packing"]  # as the reader resolved it
        e0 = ""
        spec_json = os.path.join(os.path.dirname(packing), "specimen.json")
        if os.path.isfile(spec_json):
            e0 = "%.4f" % json.load(open(spec_json))["e0"]
        if name.startswith("smooth_100g"):
            kp_100g.append(j["kp"])
        print("| %s | %d | %s | %.1f | %.4g | %.3g | %s | %.0f° | %.3f | %.2f at %.1f %% | %.2f | %.1f° | %s |" % (
            name, j["spheres"], e0, 1e3 * j["fill_height_m"], p["gravity"], j["inertial_number"], wall,
            p.get("floor_friction_angle", 0.0), j["k0"], j["kp"], 100 * j["kp_u_over_h"], line, delta, floor))
    print()
    print("| plane strain test | σc | peak φ at ε1 | Rankine's K_p |")
    print("|---|---|---|---|")
    phi_25, phi_126 = [], []
    for n in PLANE_STRAIN:
        j = summary(os.path.join(study, n))
        if j is None:
            continue
        if "_25kpa" in n:
            phi_25.append(j["peak_phi_deg"])
        if "_126kpa" in n:
            phi_126.append(j["peak_phi_deg"])
        print("| %s | %.4g Pa | %.1f° at %.1f %% | %.2f |" % (n, j["confining_stress_pa"], j["peak_phi_deg"], 100 * j["peak_eps1"],
                                                     rankine(j["peak_phi_deg"])))
    if len(kp_100g) > 1 and len(phi_25) > 1:
        kp, phi = np.array(kp_100g), np.array(phi_25)
        rk = np.array([rankine(x) for x in phi])
        print()
        print("At 100 g, %d boxes: K_p = %.2f ± %.2f (s.d.); %d layers at 25.3 kPa: φ = %.1f ± %.1f°, Rankine's K_p %.2f ± %.2f; "
              "ratio of the means %.3f" % (len(kp), kp.mean(), kp.std(ddof=1), len(phi), phi.mean(), phi.std(ddof=1), rk.mean(),
                                           rk.std(ddof=1), kp.mean() / rk.mean()))
    if len(phi_126) > 1:
        phi = np.array(phi_126)
        rk = np.array([rankine(x) for x in phi])
        print()
        print("%d layers at 126.3 kPa (the larger example box's overburden at 100 g): φ = %.1f ± %.1f°, Rankine's K_p %.2f ± %.2f"
              % (len(phi), phi.mean(), phi.std(ddof=1), rk.mean(), rk.std(ddof=1)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
