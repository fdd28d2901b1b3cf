#!/usr/bin/python3
"""Figures of a grainhodge run (PNG and PDF), in the manner of the paper's Figs. 2-5.

usage: report.py RUN_DIR [--analysis DIR] [--vortices DIR] [--out DIR] [--formats png,pdf] [--paraview] [--quiet]

Reads (each figure is skipped with a notice when its input is missing):
  RUN_DIR/timeseries.csv                        Fig. 2: phi and eps_v against eps1
  RUN_DIR/summary.json, RUN_DIR/specimen/specimen.json (optional)
                                                Fig. 2's title: the test, sigma_c, e0, I
  ANALYSIS/maps/<label>_{rotation,void_ratio}.csv, ANALYSIS/shear_zone.csv
                                                Fig. 3: rotation and void-ratio maps with the shear zone
  RUN_DIR/vortices/<label>/maps/section_<z>.csv (x,y,vz; 2D: x,y,v), .../extrema.csv
                                                Fig. 5: v_z maps with the vortex centres, one per
                                                section (fig5_vz_<label>_z<z in mm, 0.1 mm>mm), and
                                                fig5_vz_overview (the paper's strains, one colour scale)
  RUN_DIR/vortices/<label>/lines.csv            Fig. 4: 3D vortex lines
  ANALYSIS/precursor.csv, ANALYSIS/summary.json the precursor: vortex centres in the final zone
  ANALYSIS/shear_zone.csv                       inclination and thickness of the zone against eps1
With --paraview, also two pictures rendered by ParaView itself (scripts/paraview_render.py, run by
pvbatch, under xvfb-run when there is no display): paraview_particles.png (the last snapshot's
grains of RUN_DIR/snapshots/particles.xdmf, rear half, coloured by rotation) and paraview_vz.png (the
middle section of the last snapshot's VORTICES/<label>/maps.xdmf with its vortex centres).
VORTICES (--vortices; e.g. a field and window of scripts/vortex_study.sh) replaces RUN_DIR/vortices.
ANALYSIS defaults to RUN_DIR/analysis (written by `grainhodge analyze`), the figures go to
RUN_DIR/figures. Exit status 2 when RUN_DIR does not exist. Needs python3, numpy, matplotlib
(Debian: python3-numpy python3-matplotlib).
"""
import argparse
import functools
import glob
import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.lines  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

QUIET = False
MM = 1e3  # m -> mm for the axes
VORTICES = None  # --vortices: the vortex outputs' folder (default RUN_DIR/vortices)


def vortices_dir(run_dir):
    return VORTICES or os.path.join(run_dir, "vortices")


def say(message):
    if not QUIET:
        print("report: " + message, file=sys.stderr)


def read_table(path, text_columns=()):
    """A CSV with '#' comments and a header, as a dict of column arrays; None if missing or empty.

    Columns named in text_columns stay strings, the others are floats."""
    if not os.path.isfile(path):
        say("skipping %s: missing" % path)
        return None
    header, rows = None, []
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            fields = [x.strip() for x in line.split(",")]
            if header is None:
                header = fields
            elif len(fields) == len(header):
                rows.append(fields)
            else:
                say("skipping %s: a row has %d fields, the header %d" % (path, len(fields), len(header)))
                return None
    if header is None or not rows:
        say("skipping %s: no rows" % path)
        return None
    table = {}
    for k, name in enumerate(header):
        column = [r[k] for r in rows]
        table[name] = np.array(column) if name in text_columns else np.array(column, dtype=float)
    return table


def read_json(path):
    """A JSON file as a dict; None if it is missing (quietly: optional input) or unreadable."""
    if not os.path.isfile(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        say("ignoring %s: %s" % (path, e))
        return None
    return data if isinstance(data, dict) else None


def save(fig, out_dir, name, formats):
    os.makedirs(out_dir, exist_ok=True)
    for ext in formats:
        fig.savefig(os.path.join(out_dir, name + "." + ext), dpi=150, bbox_inches="tight")
    plt.close(fig)
    say("wrote %s.{%s}" % (os.path.join(out_dir, name), ",".join(formats)))


def eps_of_label(label):
    m = re.match(r"eps_([-+0-9.eE]+)$", label)
    return float(m.group(1)) if m else None


def grid_of(x, y, v):
    """Scattered x, y, value rows on a regular grid -> (x centres, y centres, 2D array [y, x])."""
    xs, ys = np.unique(np.round(x, 12)), np.unique(np.round(y, 12))
    grid = np.full((ys.size, xs.size), np.nan)
    grid[np.searchsorted(ys, np.round(y, 12)), np.searchsorted(xs, np.round(x, 12))] = v
    return xs, ys, grid


def draw_map(ax, table, label, cmap):
    xs, ys, grid = grid_of(table["x"], table["y"], table["value"])
    mesh = ax.pcolormesh(xs * MM, ys * MM, grid, shading="nearest", cmap=cmap, rasterized=True)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    plt.colorbar(mesh, ax=ax, label=label)


def zone_row(zones, eps):
    if zones is None:
        return None
    k = np.argmin(np.abs(zones["eps1"] - eps))
    if abs(zones["eps1"][k] - eps) > 5e-5 or zones["found"][k] != 1:
        return None
    return {name: zones[name][k] for name in zones}


def clip_line(p, d, lo, hi):
    """Segment of the line p + t d inside the rectangle [lo, hi] (None if it misses)."""
    t0, t1 = -np.inf, np.inf
    for k in range(2):
        if abs(d[k]) < 1e-15:
            if p[k] < lo[k] or p[k] > hi[k]:
                return None
            continue
        a, b = sorted(((lo[k] - p[k]) / d[k], (hi[k] - p[k]) / d[k]))
        t0, t1 = max(t0, a), min(t1, b)
    return (p + t0 * d, p + t1 * d) if t1 > t0 else None


def draw_zone(ax, z, table):
    """Centre line and the two edges of the shear zone (thickness measured across the band), clipped
    to the map. Returns the drawn lines, labelled for a legend (the edges once)."""
    start = np.array([z["x_start"], z["y_start"]])
    end = np.array([z["x_end"], z["y_end"]])
    d = end - start
    if np.linalg.norm(d) == 0:
        return []
    d = d / np.linalg.norm(d)
    n = np.array([-d[1], d[0]])
    lo = np.array([table["x"].min(), table["y"].min()])
    hi = np.array([table["x"].max(), table["y"].max()])
    centre = "shear-zone centre line (inclination %.1f deg)" % abs(z["inclination_deg"])
    edges = "shear-zone edges (thickness %.1f mm)" % (z["thickness"] * MM)
    if z.get("thickness_truncated") == 1:  # the profile reached the map edge: a lower bound
        edges = "shear-zone edges (thickness at least %.1f mm: the map ends first)" % (z["thickness"] * MM)
    drawn = []
    for shift, style, label in ((0.0, "w-", centre), (-0.5, "w--", edges), (0.5, "w--", edges)):
        seg = clip_line(start + shift * z["thickness"] * n, d, lo, hi)
        if seg is not None:
            if any(line.get_label() == label for line in drawn):
                label = "_" + label  # the second edge: already in the legend (an edge may miss the map)
            drawn += ax.plot([seg[0][0] * MM, seg[1][0] * MM], [seg[0][1] * MM, seg[1][1] * MM], style,
                             lw=1.2 if shift == 0 else 0.8, label=label)
    return drawn


def map_legend(fig, handles):
    """One legend for the lines drawn on a figure's maps, below the maps. A grey box: the lines are
    white, to stand out on the colour maps, and would vanish on a white legend."""
    handles = [h for h in handles if not h.get_label().startswith("_")]
    if handles:
        fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=1, fontsize=8,
                   facecolor="0.45", edgecolor="0.45", framealpha=1.0, labelcolor="white")


def test_parameters(run_dir, t):
    """The test's parameters for Fig. 2's title: what the run's summary.json, the specimen's
    specimen.json and the timeseries give; a parameter that none of them has is left out."""
    summary = read_json(os.path.join(run_dir, "summary.json")) or {}
    specimen = read_json(os.path.join(run_dir, "specimen", "specimen.json")) or {}
    what = []  # the test itself, e.g. "plane strain, membrane, 2682 spheres"
    if isinstance(summary.get("test"), str):
        what.append(summary["test"].replace("_", " "))
    if isinstance(summary.get("lateral_boundary"), str):
        what.append(summary["lateral_boundary"].replace("_", " "))
    spheres = summary.get("spheres", specimen.get("spheres"))
    if isinstance(spheres, (int, float)):
        what.append("%d spheres" % spheres)
    values = []
    sigma_c = summary.get("confining_stress_pa", specimen.get("confining_stress_pa"))
    if isinstance(sigma_c, (int, float)):
        values.append(r"$\sigma_c$ = %.4g kPa" % (sigma_c / 1e3))
    # e0 between the specimen's walls (the generator's measure, also in the run's summary) and the
    # void ratio the time series gives inside the test's boundary (with a membrane: inside its mean
    # surface, within the outer grains, so lower) are different measures: only the first is e0.
    e0 = specimen.get("e0", summary.get("initial_void_ratio"))
    if isinstance(e0, (int, float)):
        values.append(r"$e_0$ = %.3f" % e0)
    inertial = summary.get("inertial_number")
    if isinstance(inertial, (int, float)):
        values.append(r"$I$ = %.2g" % inertial)
    elif "inertial_number" in t and np.isfinite(t["inertial_number"]).any():
        values.append(r"$I$ = %.2g (median)" % np.nanmedian(t["inertial_number"]))
    return ", ".join(what), ", ".join(values)


def figure_2(run_dir, out_dir, formats):
    t = read_table(os.path.join(run_dir, "timeseries.csv"))
    if t is None:
        return
    if "eps1" not in t or "phi_deg" not in t or "epsv" not in t:
        say("skipping Fig. 2: timeseries.csv lacks eps1, phi_deg or epsv")
        return
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")  # no label over the other panel
    a.plot(t["eps1"] * 100, t["phi_deg"], "k-")
    a.set_xlabel(r"vertical strain $\varepsilon_1$ [%]")
    a.set_ylabel(r"mobilised friction angle $\phi$ [deg]")
    b.plot(t["eps1"] * 100, t["epsv"] * 100, "k-")
    b.set_xlabel(r"vertical strain $\varepsilon_1$ [%]")
    b.set_ylabel(r"volumetric strain $\varepsilon_v$ [%]")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    title = "\n".join(line for line in test_parameters(run_dir, t) if line)
    if title:
        fig.suptitle(title, fontsize=10)
    save(fig, out_dir, "fig2_friction_volumetric", formats)


def figure_3(analysis, out_dir, formats):
    maps = sorted(glob.glob(os.path.join(analysis, "maps", "*_rotation.csv")))
    if not maps:
        say("skipping Fig. 3: no maps in %s (run `grainhodge analyze` first)" % analysis)
        return
    zones = read_table(os.path.join(analysis, "shear_zone.csv"))
    for path in maps:
        label = os.path.basename(path)[: -len("_rotation.csv")]
        rotation = read_table(path)
        void = read_table(os.path.join(analysis, "maps", label + "_void_ratio.csv"))
        if rotation is None or void is None:
            continue
        eps = eps_of_label(label)
        fig, (a, b) = plt.subplots(1, 2, figsize=(7, 7))
        fig.subplots_adjust(wspace=0.6)  # room for the left colour bar label
        draw_map(a, rotation, r"mean cumulative rotation $\omega$ [deg]", "viridis")
        draw_map(b, void, "void ratio e [-]", "magma")
        z = zone_row(zones, eps) if eps is not None else None
        title = label if eps is None else r"$\varepsilon_1$ = %.1f %%" % (eps * 100)
        if z is not None:
            map_legend(fig, draw_zone(a, z, rotation))  # the same lines on both maps: one legend
            draw_zone(b, z, void)
            if not zone_supported(zones, eps):
                title += "\n(band not supported: map too small or contrast too low, see analysis/summary.json)"
        elif zones is not None and eps is not None:
            title += " (no shear zone found)"
        fig.suptitle(title)
        save(fig, out_dir, "fig3_maps_" + label, formats)


PAPER_VORTEX_STRAINS = (0.015, 0.03, 0.05, 0.10, 0.20)  # the strains of the paper's Fig. 5


def section_depth(path):
    """The depth z [m] in a section map's name, section_<z>.csv; None if the name has none."""
    try:
        return float(os.path.splitext(os.path.basename(path))[0][len("section_"):])
    except ValueError:
        return None


def section_tag(path):
    """A short name for a section in figure names: its depth in mm to 0.1 mm (z10.0mm), not the
    full-precision depth of the map's file name; the file's own name where that has no depth."""
    z = section_depth(path)
    return os.path.splitext(os.path.basename(path))[0] if z is None else "z%.1fmm" % (z * MM)


@functools.lru_cache(maxsize=None)  # Fig. 5 reads each map for its own figure and the overview
def read_vz_section(path):
    """A section map as (table, column): column is vz (3D) or v (2D snapshots: the scalar
    potential); None if the file is unusable."""
    table = read_table(path)
    column = "vz" if table is not None and "vz" in table else "v"
    if table is None or column not in table:
        say("skipping %s: no vz (or v) column" % path)
        return None
    return table, column


def vz_label(columns):
    """The colour bar's label for maps of these columns (vz and/or v)."""
    if set(columns) == {"v"}:
        return r"potential $v$ [m$^2$]"
    return r"vector potential $v_z$ [m$^2$]" + (" (2D: $v$)" if "v" in columns else "")


def draw_vz_section(ax, run_dir, path, colorbar=True, vmax=None):
    """One section's v_z map (2D: the potential v) with its extrema; returns the colour mesh, None
    if the file is unusable. vmax: the colour scale's bound (default: this map's largest |v_z|)."""
    label = os.path.basename(os.path.dirname(os.path.dirname(path)))
    read = read_vz_section(path)
    if read is None:
        return None
    table, column = read
    xs, ys, grid = grid_of(table["x"], table["y"], table[column])
    if vmax is None:
        vmax = np.nanmax(np.abs(grid)) or 1.0  # symmetric scale: the sign of v_z is the handedness
    mesh = ax.pcolormesh(xs * MM, ys * MM, grid, shading="nearest", cmap="coolwarm", vmin=-vmax, vmax=vmax,
                         rasterized=True)  # a raster in the PDF: small and fast
    if colorbar:
        plt.colorbar(mesh, ax=ax, label=vz_label([column]))
    extrema = read_table(os.path.join(vortices_dir(run_dir), label, "extrema.csv"), text_columns=("kind",))
    z_section = section_depth(path)
    if z_section is None:
        say("%s: no depth in the file name, extrema not drawn" % path)
    if extrema is not None and z_section is not None:
        depths = np.unique(extrema["section_z"].astype(float))
        nearest = depths[np.argmin(np.abs(depths - z_section))] if depths.size else None
        if nearest is not None and abs(nearest - z_section) <= 1e-4:
            on = np.abs(extrema["section_z"].astype(float) - nearest) <= 1e-9
            for kind, colour in (("right", "limegreen"), ("left", "magenta")):
                sel = on & (extrema["kind"] == kind)
                ax.scatter(extrema["x"][sel].astype(float) * MM, extrema["y"][sel].astype(float) * MM, s=60,
                           facecolors="none", edgecolors=colour, linewidths=1.5,
                           label="%s-handed vortex (%d)" % (kind, sel.sum()))
            ax.legend(loc="upper right", fontsize=7)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    eps = eps_of_label(label)
    ax.set_title(r"$\varepsilon_1$ = %.1f %%, z = %s mm" % (eps * 100 if eps is not None else float("nan"),
                                                             "?" if z_section is None else "%.1f" % (z_section * MM)),
                 fontsize=9)
    return mesh


def figure_5(run_dir, out_dir, formats):
    sections = sorted(glob.glob(os.path.join(vortices_dir(run_dir), "eps_*", "maps", "section_*.csv")))
    if not sections:
        say("skipping Fig. 5: no vortices/eps_*/maps/section_*.csv (run `grainhodge vortices` first)")
        return
    used = set()  # the figure names so far
    for path in sections:
        label = os.path.basename(os.path.dirname(os.path.dirname(path)))
        name = "fig5_vz_%s_%s" % (label, section_tag(path))
        if name in used:  # two depths that round alike: the section's index in its folder tells them apart
            siblings = [q for q in sections if os.path.dirname(q) == os.path.dirname(path)]
            name += "_%d" % siblings.index(path)
        used.add(name)
        fig, ax = plt.subplots(figsize=(4, 8))
        if draw_vz_section(ax, run_dir, path) is not None:
            save(fig, out_dir, name, formats)
        else:
            plt.close(fig)
    # The overview, as the paper's Fig. 5: a row per strain of PAPER_VORTEX_STRAINS that was
    # decomposed, a column per section (front, mid, rear by default).
    rows = []
    for eps in PAPER_VORTEX_STRAINS:
        paths = sorted(glob.glob(os.path.join(vortices_dir(run_dir), "eps_%.4f" % eps, "maps", "section_*.csv")),
                       key=lambda q: (section_depth(q) is None, section_depth(q) or 0.0))
        if paths:
            rows.append(paths)
    if not rows:
        return
    # One colour scale for all the maps, so that one colour bar reads them all and the growth of v_z
    # with strain shows; symmetric, as the sign of v_z is the handedness.
    read = [r for r in (read_vz_section(q) for paths in rows for q in paths) if r is not None]
    if not read:
        return
    vmax = max(np.nanmax(np.abs(table[column])) for table, column in read) or 1.0
    columns = max(len(r) for r in rows)
    # Constrained layout: it makes room for the shared colour bar, which tight_layout does not.
    fig, axes = plt.subplots(len(rows), columns, figsize=(2.6 * columns + 1.0, 4.2 * len(rows)), squeeze=False,
                             layout="constrained")
    mesh = None
    for i, paths in enumerate(rows):
        for j in range(columns):
            drawn = draw_vz_section(axes[i][j], run_dir, paths[j], colorbar=False, vmax=vmax) if j < len(paths) else None
            if drawn is None:
                axes[i][j].set_visible(False)
            if mesh is None:
                mesh = drawn
    if mesh is None:
        plt.close(fig)
        return
    fig.colorbar(mesh, ax=axes.ravel().tolist(), label=vz_label([column for _, column in read]), shrink=0.5,
                 aspect=40)
    save(fig, out_dir, "fig5_vz_overview", formats)


def figure_4(run_dir, out_dir, formats):
    files = sorted(glob.glob(os.path.join(vortices_dir(run_dir), "eps_*", "lines.csv")))
    if not files:
        say("skipping Fig. 4: no vortices/eps_*/lines.csv")
        return
    colours = {"right": "limegreen", "left": "magenta"}
    for path in files:
        label = os.path.basename(os.path.dirname(path))
        lines = read_table(path, text_columns=("kind",))
        if lines is None:
            continue
        fig = plt.figure(figsize=(6, 7))
        ax = fig.add_subplot(projection="3d")
        ids = lines["line_id"].astype(float)
        count = {kind: 0 for kind in colours}  # lines of each kind, for the legend
        for line_id in np.unique(ids):
            sel = ids == line_id
            kind = lines["kind"][sel][0]
            count[kind] = count.get(kind, 0) + 1
            ax.plot(lines["x"][sel].astype(float) * MM, lines["z"][sel].astype(float) * MM,
                    lines["y"][sel].astype(float) * MM, color=colours.get(kind, "grey"), lw=2)
        # Label pads keep the labels off the tick labels; the zoom shrinks the box inside its axes, as
        # the tight bounding box of a 3D plot leaves out the axis labels (they were cut off).
        ax.set_xlabel("x [mm]", labelpad=8)
        ax.set_ylabel("z (depth) [mm]", labelpad=10)
        ax.set_zlabel("y (height) [mm]", labelpad=8)
        ax.set_box_aspect(None, zoom=0.85)
        ax.legend(handles=[matplotlib.lines.Line2D([], [], color=colours[kind], lw=2,
                                                   label="%s-handed vortex lines (%d)" % (kind, count[kind]))
                           for kind in colours],
                  loc="upper left", fontsize=8)
        eps = eps_of_label(label)
        ax.set_title(r"vortex lines, $\varepsilon_1$ = %.1f %%" % (eps * 100 if eps is not None else float("nan")),
                     fontsize=10)
        save(fig, out_dir, "fig4_lines_" + label, formats)


def figure_precursor(analysis, out_dir, formats):
    p = read_table(os.path.join(analysis, "precursor.csv"))
    if p is None:
        return
    summary_path = os.path.join(analysis, "summary.json")
    earliest = {}
    if os.path.isfile(summary_path):
        with open(summary_path) as f:
            summary = json.load(f)
        earliest = (summary.get("precursor") or {}).get("earliest_identification_eps1", {})
    fig, ax = plt.subplots(figsize=(7, 4))
    has = p["has_vortices"] == 1
    ax.plot(p["eps1"][has] * 100, p["fraction_inside"][has], "go-", label="vortex centres inside the final zone")
    ax.plot(p["eps1"] * 100, p["area_share"], "k--", label="zone's share of the section area")
    styles = {"vortices": "g", "rotation": "b", "void_ratio": "r"}
    for key, colour in styles.items():
        value = earliest.get(key)
        if value is not None:
            ax.axvline(value * 100, color=colour, ls=":", label="identified from %s: %.1f %%" % (key.replace("_", " "), value * 100))
    ax.set_xlabel(r"vertical strain $\varepsilon_1$ [%]")
    ax.set_ylabel("fraction [-]")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, out_dir, "precursor", formats)


def zone_supported(zones, eps):
    """Whether the analysis counts the band at eps as a shear zone (older tables have no column: yes)."""
    if zones is None or "supported" not in zones:
        return True
    k = int(np.argmin(np.abs(zones["eps1"] - eps)))
    return zones["supported"][k] == 1


def figure_zone(analysis, out_dir, formats):
    z = read_table(os.path.join(analysis, "shear_zone.csv"))
    if z is None:
        return
    found = z["found"] == 1
    supported = found & (z["supported"] == 1) if "supported" in z else found
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")  # no label over the other panel
    # Bands the analysis does not support (map too small, contrast too low) as open grey marks.
    weak = found & ~supported
    a.plot(z["eps1"][supported] * 100, z["inclination_deg"][supported], "ko-", label="shear zone")
    a.plot(z["eps1"][weak] * 100, z["inclination_deg"][weak], "o", mfc="none", color="0.5", label="not supported")
    a.set_ylabel("inclination to the horizontal [deg]")
    b.plot(z["eps1"][supported] * 100, z["thickness"][supported] * MM, "ko-")
    b.plot(z["eps1"][weak] * 100, z["thickness"][weak] * MM, "o", mfc="none", color="0.5")
    b.set_ylabel("thickness (FWHM of the rotation profile) [mm]")
    if weak.any():
        a.legend(fontsize=7)
    for ax in (a, b):
        ax.set_xlabel(r"vertical strain $\varepsilon_1$ [%]")
        ax.grid(alpha=0.3)
    save(fig, out_dir, "shear_zone", formats)


def paraview_pictures(run_dir, out_dir):
    """Renders the two ParaView pictures; returns 0, or 1 (with a message) when ParaView cannot."""
    import shutil
    import subprocess
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "paraview_render.py")
    pvbatch = shutil.which("pvbatch")
    if not pvbatch or not os.path.exists(script):
        print("report: error: --paraview needs pvbatch (Debian: paraview) and %s" % script, file=sys.stderr)
        return 1
    command = [pvbatch, script, "--out", out_dir]
    particles = os.path.join(run_dir, "snapshots", "particles.xdmf")
    if os.path.exists(particles):
        command += ["--particles", particles]
    else:
        say("skipped paraview_particles: no %s (the run's output.paraview was off)" % particles)
    vortices = vortices_dir(run_dir)
    with_maps = [os.path.dirname(p) for p in glob.glob(os.path.join(vortices, "*", "maps.xdmf"))]
    with_maps = [d for d in with_maps if eps_of_label(os.path.basename(d)) is not None]
    if with_maps:
        command += ["--vortices", max(with_maps, key=lambda d: eps_of_label(os.path.basename(d)))]
    else:
        say("skipped paraview_vz: no %s/eps_<strain>/maps.xdmf" % vortices)
    if len(command) == 4:
        return 0
    if not os.environ.get("DISPLAY"):
        xvfb = shutil.which("xvfb-run")
        if not xvfb:
            print("report: error: --paraview without a display needs xvfb-run (Debian: xvfb)", file=sys.stderr)
            return 1
        command = [xvfb, "-a", "-s", "-screen 0 1280x1024x24"] + command
    os.makedirs(out_dir, exist_ok=True)
    import time
    for attempt in range(3):  # xvfb-run's server is now and then not ready for its first client
        if attempt:
            time.sleep(1.0)
        done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if done.returncode == 0:
            for line in done.stdout.splitlines():
                if line.startswith("paraview_render.py: "):
                    say("wrote " + line[len("paraview_render.py: "):])
            return 0
    print("report: error: ParaView failed (status %d):\n%s" % (done.returncode, done.stdout[-3000:]), file=sys.stderr)
    return 1


def main():
    global QUIET, VORTICES
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir")
    parser.add_argument("--analysis", help="output of `grainhodge analyze` (default RUN_DIR/analysis)")
    parser.add_argument("--out", help="folder for the figures (default RUN_DIR/figures)")
    parser.add_argument("--vortices", help="folder of the vortex outputs, <label>/... (default RUN_DIR/vortices)")
    parser.add_argument("--formats", default="png,pdf", help="comma-separated matplotlib formats")
    parser.add_argument("--paraview", action="store_true", help="also render pictures with ParaView (pvbatch)")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args()
    QUIET = args.quiet
    VORTICES = args.vortices
    if not os.path.isdir(args.run_dir):
        print("report: error: %s: no such run directory" % args.run_dir, file=sys.stderr)
        return 2
    analysis = args.analysis or os.path.join(args.run_dir, "analysis")
    out_dir = args.out or os.path.join(args.run_dir, "figures")
    formats = [f for f in args.formats.split(",") if f]
    figure_2(args.run_dir, out_dir, formats)
    figure_3(analysis, out_dir, formats)
    figure_4(args.run_dir, out_dir, formats)
    figure_5(args.run_dir, out_dir, formats)
    figure_precursor(analysis, out_dir, formats)
    figure_zone(analysis, out_dir, formats)
    return paraview_pictures(args.run_dir, out_dir) if args.paraview else 0


if __name__ == "__main__":
    sys.exit(main())
