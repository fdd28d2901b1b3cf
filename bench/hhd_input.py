#!/usr/bin/env python3
"""Writes an HHD benchmark input (x,y,z,r,dx,dy,dz) built from the real YADE packing.

The 10 000-sphere packing ../shared/bench/packing_10k.csv (2.25 x 7.88 x 4.50 cm) is tiled
--tiles times per axis (tile pitch = its box) and cut to --box (default: the paper's 4 x 14 x 8 cm
specimen, which keeps about 56 000 spheres of a 2 x 2 x 2 tiling). The increment is smooth plus
noise: a simple shear, a Gaussian vortex about z, a dilation bump and uniform noise, all of
order 1e-5 m (a DEM step window of the plane strain test). Deterministic (fixed seed).

    python3 bench/hhd_input.py --out /tmp/hhd56k.csv                  # 56k nodes, 4 x 14 x 8 cm
    python3 bench/hhd_input.py --tiles 1 1 1 --box 0 0 0 --out p10k.csv  # the packing as it is
"""
import argparse
import math
import random
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--packing", default="../shared/bench/packing_10k.csv")
    ap.add_argument("--tiles", type=int, nargs=3, default=[2, 2, 2])
    ap.add_argument("--box", type=float, nargs=3, default=[0.04, 0.14, 0.08],
                    help="cut to [0,bx]x[0,by]x[0,bz] (0 = no cut on that axis)")
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    box = None
    spheres = []
    with open(a.packing) as f:
        for line in f:
            if line.startswith("# box"):
                box = [float(v) for v in line.split()[2:8]]
                continue
            if line.startswith("#") or line.startswith("x"):
                continue
            spheres.append([float(v) for v in line.split(",")[:4]])
    if box is None:
        sys.exit("packing has no '# box' line")
    lo, hi = box[:3], box[3:]
    pitch = [hi[k] - lo[k] for k in range(3)]
    rng = random.Random(a.seed)
    rows = []
    for i in range(a.tiles[0]):
        for j in range(a.tiles[1]):
            for k in range(a.tiles[2]):
                for x, y, z, r in spheres:
                    p = [x - lo[0] + i * pitch[0], y - lo[1] + j * pitch[1], z - lo[2] + k * pitch[2]]
                    if any(a.box[q] > 0 and p[q] > a.box[q] for q in range(3)):
                        continue
                    rows.append((p, r))
    ext = [max(p[q] for p, _ in rows) for q in range(3)]
    c = [0.5 * e for e in ext]
    amp = 1e-5
    with open(a.out, "w") as f:
        f.write("x,y,z,r,dx,dy,dz\n")
        for p, r in rows:
            X, Y, Z = (p[0] - c[0]) / ext[0], (p[1] - c[1]) / ext[1], (p[2] - c[2]) / ext[2]
            g = math.exp(-(X * X + Y * Y) / 0.05)
            bump = math.exp(-(X * X + Y * Y + Z * Z) / 0.1)
            d = [amp * (0.5 * Y - 2.0 * Y * g + 0.3 * X * bump),
                 amp * (-0.2 * Y + 2.0 * X * g + 0.3 * Y * bump),
                 amp * (0.1 * math.sin(3 * X) + 0.3 * Z * bump)]
            d = [v + amp * 0.3 * rng.uniform(-1, 1) for v in d]
            f.write("%.17g,%.17g,%.17g,%.17g,%.6e,%.6e,%.6e\n" % (p[0], p[1], p[2], r, d[0], d[1], d[2]))
    print("%s: %d nodes, extent %.4f x %.4f x %.4f m" % (a.out, len(rows), ext[0], ext[1], ext[2]))


if __name__ == "__main__":
    main()
