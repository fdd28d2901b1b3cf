#!/usr/bin/python3
"""The 2D passive wall test (issue 24): K against u/H, and the shear zones behind the wall.

usage: plot_passive_wall.py OUT.png RUN_DIR [RUN_DIR ...] [--labels a,b] [--rankine-phi-deg 38.9]
                            [--maps 0.05,0.15] [--limit-deg 30]

Top: K = 2E/(γH²) of every run's timeseries.csv against the wall's displacement u/H, with
Rankine's K_p = (1 + sin φ)/(1 − sin φ) as a line when --rankine-phi-deg is given. Below: the
discs of the first run's snapshots/u_<u/H>.csv coloured by their rotation about z since the push
began (clipped at ±--limit-deg), one panel per --maps value: the rotations show where the grains
shear without any averaging.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

import grainhodge as gh  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out")
    p.add_argument("runs", nargs="+")
    p.add_argument("--labels", default="")
    p.add_argument("--rankine-phi-deg", type=float, default=None)
    p.add_argument("--maps", default="")
    p.add_argument("--limit-deg", type=float, default=30.0)
    a = p.parse_args()
    labels = a.labels.split(",") if a.labels else [os.path.basename(os.path.normpath(r)) for r in a.runs]
    maps = [float(x) for x in a.maps.split(",") if x]
    fig, axes = plt.subplots(1 + len(maps), 1, figsize=(7.5, 3.0 + 2.4 * len(maps)), squeeze=False,
                             gridspec_kw={"height_ratios": [1.3] + [1.0] * len(maps)})
    ax = axes[0][0]
    for run, label in zip(a.runs, labels):
        t = gh.read_table(os.path.join(run, "timeseries.csv"))
        ax.plot(100 * t["u_over_h"], t["k"], lw=1, label=label)
    if a.rankine_phi_deg is not None:
        s = np.sin(np.radians(a.rankine_phi_deg))
        ax.axhline((1 + s) / (1 - s), color="k", ls="--", lw=0.8,
                   label=r"Rankine, $\varphi$ = %.1f$^\circ$" % a.rankine_phi_deg)
    ax.set_xlabel("u/H [%]")
    ax.set_ylabel(r"K = 2E/($\gamma$H$^2$)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    mappable = None
    xlim = [np.inf, -np.inf]
    for ax, u in zip(axes[1:, 0], maps):
        path = os.path.join(a.runs[0], "snapshots", "u_%.4f.csv" % u)
        if not os.path.isfile(path):
            print("plot_passive_wall: no snapshot %s" % path, file=sys.stderr)
            return 2
        s = gh.read_snapshot(path)
        discs = [Circle((x * 1e3, y * 1e3), r * 1e3) for x, y, r in zip(s["x"], s["y"], s["r"])]
        col = PatchCollection(discs, cmap="coolwarm", linewidths=0)
        col.set_array(np.clip(np.degrees(s["rotz"]), -a.limit_deg, a.limit_deg))
        col.set_clim(-a.limit_deg, a.limit_deg)
        ax.add_collection(col)
        mappable = col
        xlim = [min(xlim[0], (s["x"] - s["r"]).min() * 1e3 - 2), max(xlim[1], (s["x"] + s["r"]).max() * 1e3 + 2)]
        ax.set_ylim(0, (s["y"] + s["r"]).max() * 1e3 + 2)
        ax.set_aspect("equal")
        ax.set_title("u/H = %g %%" % (100 * u), fontsize=9)
        ax.set_ylabel("y [mm]")
    for ax in axes[1:, 0]:
        ax.set_xlim(*xlim)
    fig.subplots_adjust(hspace=0.45)
    if maps:
        axes[-1][0].set_xlabel("x [mm]")
        fig.colorbar(mappable, ax=axes[1:, 0].tolist(), label="rotation about z [deg]", shrink=0.8)
    fig.savefig(a.out, dpi=130, bbox_inches="tight")
    return 0


if __name__ == "__main__":
    sys.exit(main())
