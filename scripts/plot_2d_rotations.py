#!/usr/bin/python3
"""The discs of a 2D run coloured by their cumulative rotation about z (issue 24).

usage: plot_2d_rotations.py RUN_DIR OUT.png [--strains 0.05,0.1,0.2,0.3] [--limit-deg 30]

Reads RUN_DIR/snapshots/eps_<strain>.csv (written by `grainhodge run` on a 2D packing) with the
package's reader and draws every disc at its radius, coloured by rot_z in degrees (clipped at
±--limit-deg), one panel per strain. The grains' own rotations show the shear zone without any
averaging (the cell maps of `analyze` are not built for 2D yet).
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


def draw_rotations(ax, s, limit_deg):
    """Every disc of snapshot `s` (gh.read_snapshot) at its radius, in mm, coloured by rot_z in
    degrees clipped at ±limit_deg; the y axis from 0 to the top grain, equal aspect. Returns the
    collection (for a colour bar)."""
    discs = [Circle((x * 1e3, y * 1e3), r * 1e3) for x, y, r in zip(s["x"], s["y"], s["r"])]
    col = PatchCollection(discs, cmap="coolwarm", linewidths=0)
    col.set_array(np.clip(np.degrees(s["rotz"]), -limit_deg, limit_deg))
    col.set_clim(-limit_deg, limit_deg)
    ax.add_collection(col)
    ax.set_ylim(0, (s["y"] + s["r"]).max() * 1e3 + 2)
    ax.set_aspect("equal")
    return col


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run")
    p.add_argument("out")
    p.add_argument("--strains", default="0.05,0.1,0.2,0.3")
    p.add_argument("--limit-deg", type=float, default=30.0)
    a = p.parse_args()
    strains = [float(x) for x in a.strains.split(",") if x]
    fig, axes = plt.subplots(1, len(strains), figsize=(2.6 * len(strains), 5.2), squeeze=False)
    mappable = None
    for ax, e in zip(axes[0], strains):
        path = os.path.join(a.run, "snapshots", "eps_%.4f.csv" % e)
        if not os.path.isfile(path):
            print("plot_2d_rotations: no snapshot %s" % path, file=sys.stderr)
            return 2
        s = gh.read_snapshot(path)
        mappable = draw_rotations(ax, s, a.limit_deg)
        ax.set_xlim((s["x"] - s["r"]).min() * 1e3 - 2, (s["x"] + s["r"]).max() * 1e3 + 2)
        ax.set_title(r"$\varepsilon_1$ = %g %%" % (100 * e), fontsize=9)
        ax.set_xlabel("x [mm]")
    axes[0][0].set_ylabel("y [mm]")
    fig.colorbar(mappable, ax=axes[0].tolist(), label=r"rotation about z [deg]", shrink=0.8)
    fig.savefig(a.out, dpi=130, bbox_inches="tight")
    return 0


if __name__ == "__main__":
    sys.exit(main())
