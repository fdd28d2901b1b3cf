#!/usr/bin/python3
"""Side-by-side figure and table of several grainhodge runs (issue 9's boundary comparison).

usage: compare_runs.py --out DIR RUN_DIR... [--labels A,B,...] [--residual-window 0.05] [--formats png,pdf]

For each RUN_DIR (its timeseries.csv and run.json; summary.json if the run finished, else the last
line of RUN_DIR.log, the reason it stopped): the test and lateral boundary, peak phi and
the eps1 at the peak, the residual phi (mean over the last --residual-window of strain; none for a
run that stopped early or is shorter than twice the window), eps_v at
its minimum (largest contraction) and at the end, the largest |sigma3/sigma_c - 1| (and sigma2 in
triaxial) after eps1 = 0.1 %, and the shear steps and wall time. Writes DIR/comparison.json, the same
as a Markdown table in DIR/comparison.md, and the figure DIR/comparison.{png,pdf}: phi and eps_v
against eps1, one curve per run, named by --labels (default: the test and boundary; runs with the
same default name get a colour each). Exit status 2 when a run lacks its timeseries.csv or run.json.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import report  # noqa: E402  (read_table, save, plt)

plt = report.plt
np = report.np


def summarize(run_dir, window):
    t = report.read_table(os.path.join(run_dir, "timeseries.csv"))
    run_path = os.path.join(run_dir, "run.json")
    if t is None or not os.path.isfile(run_path):
        raise FileNotFoundError("%s: needs timeseries.csv and run.json" % run_dir)
    summary_path = os.path.join(run_dir, "summary.json")
    if os.path.isfile(summary_path):
        with open(summary_path, encoding="utf-8") as f:
            s = json.load(f)
        stopped = None
    else:  # stopped early: what the scenario says, and why it stopped
        with open(run_path, encoding="utf-8") as f:
            scenario_file = json.load(f)["scenario"]
        s = {"test": scenario_value(scenario_file, "type"), "lateral_boundary": scenario_value(scenario_file, "lateral_boundary")}
        log = os.path.normpath(run_dir) + ".log"
        stopped = open(log, encoding="utf-8").read().strip().splitlines()[-1] if os.path.isfile(log) else "stopped early"
    eps, phi, epsv = t["eps1"], t["phi_deg"], t["epsv"]
    final = float(eps[-1])
    tail = eps >= final - window
    k = int(phi.argmax())
    sigma_c = 200e3 if stopped else s["confining_stress_pa"]
    late = eps >= 0.001
    lateral = np.abs(t["sigma3"][late] / sigma_c - 1).max() if late.any() else float("nan")
    if s["test"] == "triaxial" and late.any():
        lateral = max(lateral, np.abs(t["sigma2"][late] / sigma_c - 1).max())
    return {
        "run": os.path.basename(os.path.normpath(run_dir)),
        "test": s["test"],
        "lateral_boundary": s["lateral_boundary"],
        "stopped": stopped,
        "final_strain": final,
        "peak_phi_deg": float(phi[k]),
        "peak_eps1": float(eps[k]),
        "residual_phi_deg": float(phi[tail].mean()) if stopped is None and final >= 2 * window else None,
        "residual_window": [final - window, final],
        "min_epsv": float(epsv.min()),
        "eps1_at_min_epsv": float(eps[int(epsv.argmin())]),
        "final_epsv": float(epsv[-1]),
        "max_lateral_stress_error": float(lateral),
        "shear_steps": int(t["step"][-1]),
    }, t


def scenario_value(path, key):
    """The string value of `key = "..."` in a scenario file (enough for test.type and lateral_boundary)."""
    with open(path, encoding="utf-8") as f:
        for line in f:
            k, _, v = line.partition("=")
            if k.strip() == key:
                return v.split("#")[0].strip().strip('"')
    return "?"


def markdown(rows):
    head = ("| run | peak φ [°] at ε1 | φ [°] at the end (mean over ε1 range) | εv min at ε1 | εv at the end | max lateral stress error | steps | ended |\n"
            "|---|---|---|---|---|---|---|---|\n")
    body = ""
    for r in rows:
        residual = "–" if r["residual_phi_deg"] is None else "%.1f (%.0f–%.0f %%)" % (
            r["residual_phi_deg"], 100 * r["residual_window"][0], 100 * r["residual_window"][1])
        body += "| %s | %.1f at %.1f %% | %s | %.2f %% at %.1f %% | %.1f %% | %.3f %% | %d | %s |\n" % (
            r["label"], r["peak_phi_deg"], 100 * r["peak_eps1"],
            residual, 100 * r["min_epsv"],
            100 * r["eps1_at_min_epsv"], 100 * r["final_epsv"], 100 * r["max_lateral_stress_error"], r["shear_steps"],
            "at ε1 = %.1f %%" % (100 * r["final_strain"]) if r["stopped"] is None else "stopped at ε1 = %.1f %% (see below)" % (100 * r["final_strain"]))
    return head + body


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--out", required=True)
    parser.add_argument("--residual-window", type=float, default=0.05)
    parser.add_argument("--formats", default="png,pdf")
    parser.add_argument("--labels", default="", help="comma-separated names of the runs, in order")
    args = parser.parse_args()
    labels = [x for x in args.labels.split(",")] if args.labels else []
    if labels and len(labels) != len(args.runs):
        print("compare_runs: error: %d labels for %d runs" % (len(labels), len(args.runs)), file=sys.stderr)
        return 2
    rows, tables = [], []
    for run in args.runs:
        try:
            row, table = summarize(run, args.residual_window)
        except (FileNotFoundError, KeyError) as e:
            print("compare_runs: error: %s" % e, file=sys.stderr)
            return 2
        row["label"] = labels[len(rows)] if labels else "%s, %s" % (row["test"].replace("_", " "), row["lateral_boundary"].replace("_", " "))
        rows.append(row)
        tables.append(table)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "comparison.json"), "w", encoding="utf-8") as f:
        json.dump(rows, f, indent=2)
    with open(os.path.join(args.out, "comparison.md"), "w", encoding="utf-8") as f:
        f.write(markdown(rows))
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    styles = {"membrane": "-", "servo_walls": "--"}
    colours = {"plane_strain": "k", "triaxial": "tab:red"}
    names = labels or ["%s, %s" % (r["test"].replace("_", " "), r["lateral_boundary"].replace("_", " ")) for r in rows]
    distinct = len(set(names)) == len(names) and not labels
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (r, t) in enumerate(zip(rows, tables)):
        colour = colours.get(r["test"], "tab:blue") if distinct else cycle[k % len(cycle)]
        style = dict(ls=styles.get(r["lateral_boundary"], ":"), color=colour, label=names[k])
        a.plot(t["eps1"] * 100, t["phi_deg"], **style)
        b.plot(t["eps1"] * 100, t["epsv"] * 100, **style)
    a.set_ylabel(r"mobilised friction angle $\phi$ [deg]")
    b.set_ylabel(r"volumetric strain $\varepsilon_v$ [%] (> 0: dilation)")
    a.set_ylim(bottom=0)
    for ax in (a, b):
        ax.set_xlabel(r"vertical strain $\varepsilon_1$ [%]")
        ax.grid(alpha=0.3)
    a.legend(fontsize=8)
    formats = [x for x in args.formats.split(",") if x]
    report.save(fig, args.out, "comparison", formats)
    sys.stdout.write(markdown(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
