#!/usr/bin/python3
"""Tiles a packing CSV (x,y,z,r with a '# box' line) nx x ny x nz times into a larger one: the
scale test of a distributed run (docs/performance.md, issue 21). The tiles' seams keep the walls'
looser layers, which the test's consolidation closes; the result is a dense specimen, not the
generator's (its e0 is reported, not tuned).

  /usr/bin/python3 scripts/tile_packing.py tests/data/packing_10k.csv 5 2 10 runs/tiled_1m/packing.csv
"""
import sys

import numpy as np


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    src, nx, ny, nz, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
    if min(nx, ny, nz) < 1:
        sys.exit("tile_packing.py: the counts must be positive")
    box = None
    with open(src) as f:
        for line in f:
            if line.startswith("# box"):
                box = np.array([float(v) for v in line.split()[2:8]])
                break
    if box is None:
        sys.exit(f"tile_packing.py: {src} has no '# box' line")
    with open(src) as f:
        rows = [line for line in f if line.strip() and not line.startswith("#")]
    if rows[0].strip() != "x,y,z,r":
        sys.exit(f"tile_packing.py: {src}: expected the header x,y,z,r")
    data = np.loadtxt(rows[1:], delimiter=",", ndmin=2)
    xyz = data[:, :3] - box[:3]
    r = data[:, 3]
    size = box[3:] - box[:3]
    parts = []
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                parts.append(xyz + size * np.array([i, j, k]))
    tiled = np.concatenate(parts)
    radii = np.tile(r, nx * ny * nz)
    hi = size * np.array([nx, ny, nz])
    with open(out, "w") as f:
        f.write(f"# box 0 0 0 {hi[0]:.10g} {hi[1]:.10g} {hi[2]:.10g}\n")
        f.write(f"# {nx} x {ny} x {nz} tiles of {src}\n")
        f.write("x,y,z,r\n")
        np.savetxt(f, np.column_stack([tiled, radii]), fmt="%.10g", delimiter=",")
    print(f"{out}: {len(radii)} spheres in a {hi[0]:.4g} x {hi[1]:.4g} x {hi[2]:.4g} m box")


if __name__ == "__main__":
    main()
