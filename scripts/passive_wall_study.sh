#!/usr/bin/env bash
# The passive wall measurements of docs/validation.md, "Passive wall" (issue 24): a 12 × 4 cm box
# of the paper's grading (1 300 spheres) with a frictionless wall at 100 g (I = 1e-3) and at 1 g
# (I = 1e-3 and 5e-4), rough walls (18° and 45°), a wall of grains and a rough floor at 100 g; four specimens (seeds 1–4) of the box at
# 100 g and of the 4 × 14 cm layer of examples/specimen_2d.toml in the 2D plane strain test at the
# box's mean overburden γH/2 = 25.3 kPa, for Rankine's φ and the spread between specimens; the
# plane strain test at 505 Pa (the example's overburden at 1 g); then a table
# (scripts/passive_wall_table.py). About 45 min on one core.
# The example itself (24 × 8 cm, 1 g) is the README's passive block, into runs/passive_wall_2d.
#
#   bash scripts/passive_wall_study.sh [OUT_DIR]     (default runs/passive_wall_study)
# Environment: G (the grainhodge binary, default build/apps/grainhodge/grainhodge).
set -euo pipefail
cd "$(dirname "$0")/.."
G=${G:-build/apps/grainhodge/grainhodge}
OUT=${1:-runs/passive_wall_study}
mkdir -p "$OUT"
g() { "$G" --quiet --threads 1 "$@"; }
# specimen NAME WIDTH HEIGHT SEED: a dense 2D layer of the paper's grading into $OUT/NAME.
specimen() {
  [ -f "$OUT/$1/specimen.csv" ] && return 0
  printf 'dimension = 2\ne0 = 0.20\nconfining_stress = 200e3\nseed = %s\n[box]\nwidth_x = %s\nheight_y = %s\ndepth_z = 0.0025\n' "$4" "$2" "$3" > "$OUT/$1.toml"
  g specimen "$OUT/$1.toml" --out "$OUT/$1"
}
# passive NAME BOX GRAVITY INERTIAL_NUMBER WALL_FRICTION_DEG [MORE_TEST_KEYS]
passive() {
  [ -f "$OUT/$1/summary.json" ] && return 0
  printf '[specimen]\npacking = "%s/specimen.csv"\n[test]\ntype = "passive_wall"\ngravity = %s\ninertial_number = %s\nwall_friction_angle = %s\n%sfinal_displacement = 0.2\n[output]\nsnapshots = [0.0, 0.05, 0.1, 0.2]\n[watchdog]\nmax_kinetic_ratio = 10.0\n' \
    "$2" "$3" "$4" "$5" "${6:-}" > "$OUT/$1.toml"
  g run "$OUT/$1.toml" --out "$OUT/$1" --force
}
# plane_strain NAME LAYER CONFINING_STRESS (the 1 kPa floor of plausible confining stresses is
# passed with --allow-implausible for 505 Pa)
plane_strain() {
  [ -f "$OUT/$1/summary.json" ] && return 0
  printf '[specimen]\npacking = "%s/specimen.csv"\n[test]\ntype = "plane_strain"\nconfining_stress = %s\ninertial_number = 1e-3\nfinal_strain = 0.12\n[consolidation]\nfrictionless = false\n[output]\nsnapshot_strains = [0.0]\nsnapshot_interval = 0.0\nparaview = false\n[watchdog]\nmax_kinetic_ratio = 10.0\n' \
    "$2" "$3" > "$OUT/$1.toml"
  g --allow-implausible run "$OUT/$1.toml" --out "$OUT/$1" --force
}
specimen box 0.12 0.04 1
passive smooth_100g box 981.0 1e-3 0.0
passive smooth_1g box 9.81 1e-3 0.0
passive smooth_1g_i5e-4 box 9.81 5e-4 0.0
passive rough18_100g box 981.0 1e-3 18.0
passive rough45_100g box 981.0 1e-3 45.0
# The very rough wall (a wall of grains) and a rough floor (δ = the grains' 18°), alone and together.
passive grains_100g box 981.0 1e-3 0.0 $'wall = "grains"\n'
passive smooth_floor18_100g box 981.0 1e-3 0.0 $'floor_friction_angle = 18.0\n'
passive grains_floor18_100g box 981.0 1e-3 0.0 $'wall = "grains"\nfloor_friction_angle = 18.0\n'
for seed in 1 2 3 4; do
  specimen "layer_s$seed" 0.04 0.14 "$seed"
  plane_strain "plane_strain_25kpa_s$seed" "layer_s$seed" 25.26e3
  [ "$seed" = 1 ] && continue
  specimen "box_s$seed" 0.12 0.04 "$seed"
  passive "smooth_100g_s$seed" "box_s$seed" 981.0 1e-3 0.0
done
plane_strain plane_strain_505pa_s1 layer_s1 505.0
# The larger example box (examples/passive_wall_2d_large.toml, 60 x 20 cm at 100 g): its mean
# overburden gamma*H/2 = 126.3 kPa, for Rankine's phi there.
for seed in 1 2 3 4; do plane_strain "plane_strain_126kpa_s$seed" "layer_s$seed" 126.3e3; done
/usr/bin/python3 scripts/passive_wall_table.py "$OUT" | tee "$OUT/table.md"
