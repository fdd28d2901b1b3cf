#!/usr/bin/env bash
# Draws the README's headline figure (docs/figures/readme_fig2.png) from a paper run folder, with
# the current code's report script, and prints the numbers its caption quotes.
#   bash scripts/readme_figure.sh runs/plane_strain_paper
# (the run: `grainhodge run examples/plane_strain_paper.toml --out runs/plane_strain_paper`).
set -euo pipefail
RUN=${1:?usage: readme_figure.sh RUN_DIR}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
/usr/bin/python3 "$ROOT/scripts/report.py" "$RUN" --out "$TMP" --formats png --quiet
cp "$TMP/fig2_friction_volumetric.png" "$ROOT/docs/figures/readme_fig2.png"
/usr/bin/python3 - "$RUN" <<'PY'
import json, sys
run = sys.argv[1]
s = json.load(open(run + "/summary.json"))
rows = [l for l in open(run + "/timeseries.csv") if not l.startswith("#")]
head = rows[0].strip().split(",")
t = [dict(zip(head, map(float, r.split(",")))) for r in rows[1:]]
last = t[-1]
print("spheres %d, peak phi %.1f deg at eps1 %.1f %%, final eps1 %.1f %%: phi %.1f deg, width %+.0f %%" % (
    s["spheres"], s["peak_phi_deg"], 100 * s["peak_eps1"], 100 * last["eps1"], last["phi_deg"],
    100 * (last["width"] / t[0]["width"] - 1)))
PY
echo "wrote docs/figures/readme_fig2.png"
