#!/usr/bin/env bash
# Makes settle.lammpstrj, the LAMMPS dump the import tests read (tests/specimen/test_lammps_dump.cpp,
# tests/cli/test_convert.cpp): the spheres of ../packing_10k.csv inside a 13.5 × 27 × 9 mm box,
# settling for 600 steps under a strong gravity between frictional walls (LAMMPS GRANULAR package,
# Debian's `lammps`), dumped every 200 steps with `dump custom` (id, type, x y z, radius, velocities,
# angular velocities). Rerun: bash tests/data/lammps/make_dump.sh (needs `lmp`).
set -euo pipefail
cd "$(dirname "$0")"
/usr/bin/python3 - ../packing_10k.csv packing.data <<'PY'
import sys
src, dst = sys.argv[1], sys.argv[2]
lo, hi = (0.0, 0.0, 0.0), (0.0135, 0.027, 0.009)
pts = []
for line in open(src):
    s = line.strip()
    if not s or s.startswith('#') or s[0].isalpha():
        continue
    x, y, z, r = (float(t) for t in s.split(',')[:4])
    if all(lo[a] + r <= p <= hi[a] - r for a, p in enumerate((x, y, z))):
        pts.append((x, y, z, r))
with open(dst, 'w') as f:
    f.write('spheres of packing_10k.csv inside the box\n\n%d atoms\n1 atom types\n\n' % len(pts))
    f.write('%.9g %.9g xlo xhi\n%.9g %.9g ylo yhi\n%.9g %.9g zlo zhi\n\nAtoms # sphere\n\n' % (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]))
    for i, (x, y, z, r) in enumerate(pts):
        f.write('%d 1 %.9g 2550 %.9g %.9g %.9g\n' % (i + 1, 2 * r, x, y, z))
PY
cat > in.settle <<'IN'
units si
atom_style sphere
atom_modify map array
boundary f f f
newton off
comm_modify vel yes
read_data packing.data
neighbor 0.0003 bin
neigh_modify delay 0
pair_style granular
pair_coeff * * hooke 3.75e5 0.0 tangential linear_history 1.125e5 0.0 0.3249 rolling sds 7.9e4 0.0 0.4
fix wx all wall/gran granular hooke 3.75e5 0.0 tangential linear_history 1.125e5 0.0 0.3249 xplane 0.0 0.0135
fix wy all wall/gran granular hooke 3.75e5 0.0 tangential linear_history 1.125e5 0.0 0.3249 yplane 0.0 0.027
fix wz all wall/gran granular hooke 3.75e5 0.0 tangential linear_history 1.125e5 0.0 0.3249 zplane 0.0 0.009
fix g all gravity 1000.0 vector 0 -1 0
fix integ all nve/sphere
timestep 1e-6
dump d all custom 200 settle.lammpstrj id type x y z radius vx vy vz omegax omegay omegaz
dump_modify d sort id format float %.10g
thermo 0
run 600
IN
lmp -in in.settle -log none -screen none
rm -f packing.data
