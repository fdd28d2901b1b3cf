#!/usr/bin/python3
"""The 2D passive wall test (issue 24): K against u/H, and the shear zones behind the wall.

usage: plot_passive_wall.py OUT.png RUN_DIR [RUN_DIR ...] [--labels "a;b"] [--rankine-phi-deg 38.9]
                            [--maps 0.05,0.15] [--limit-deg 30] [--vortices DIR]

Top: K = 2E/(γH²) of every run's timeseries.csv against the wall's displacement u/H, with
Rankine's K_p = (1 + sin φ)/(1 − sin φ) as a line when --rankine-phi-deg is given. Below: the
discs of the first run's snapshots/u_<u/H>.csv coloured by their rotation about z since the push
began (clipped at ±--limit-deg), one panel per --maps value: the rotations show where the grains
shear without any averaging. With --vortices, the vortex centres of DIR/u_<u/H>/extrema.csv
(`grainhodge vortices` on the snapshot's decomposition) are marked on the maps: + right-handed
(clockwise), x left-handed.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import grainhodge as gh  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_2d_rotations import draw_rotations  # noqa: E402  (the discs, one way for both figures)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out")
    p.add_argument("runs", nargs="+")
    p.add_argument("--labels", default="")
    p.add_argument("--rankine-phi-deg", type=float, default=None)
    p.add_argument("--maps", default="")
    p.add_argument("--limit-deg", type=float, default=30.0)
    p.add_argument("--vortices", default="")
    a = p.parse_args()
    labels = a.labels.split(";") if a.labels else [os.path.basename(os.path.normpath(r)) for r in a.runs]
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
    ax.legend(fontsize=7, loc="lower right", ncol=2)
    ax.grid(alpha=0.3)
    mappable = None
    xlim = [np.inf, -np.inf]
    for ax, u in zip(axes[1:, 0], maps):
        path = os.path.join(a.runs[0], "snapshots", "u_%.4f.csv" % u)
        if not os.path.isfile(path):
            print("plot_passive_wall: no snapshot %s" % path, file=sys.stderr)
            return 2
        s = gh.read_snapshot(path)
        mappable = draw_rotations(ax, s, a.limit_deg)
        xlim = [min(xlim[0], (s["x"] - s["r"]).min() * 1e3 - 2), max(xlim[1], (s["x"] + s["r"]).max() * 1e3 + 2)]
        ax.set_title("u/H = %g %%" % (100 * u), fontsize=9)
        extrema = os.path.join(a.vortices, "u_%.4f" % u, "extrema.csv") if a.vortices else ""
        if extrema and os.path.isfile(extrema):
            with open(extrema) as f:  # the kind column is text: the csv module, not gh.read_table
                rows = list(csv.DictReader(f))
            for kind, marker in (("right", "+"), ("left", "x")):
                xy = np.array([(float(r["x"]), float(r["y"])) for r in rows if r["kind"] == kind]).reshape(-1, 2)
                if len(xy):
                    ax.scatter(xy[:, 0] * 1e3, xy[:, 1] * 1e3, marker=marker, s=90, c="k", lw=1.5, zorder=3)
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
