#!/usr/bin/python3
"""The DEM step's phases against the machine's limits (issue 25; docs/performance.md, "Roofline").

Reads what bench/roofline.sh measured and prints one table per phase of the step:
  - time: perf's cpu-clock samples of `grainhodge bench --threads 1` (each sample's address);
  - instructions, loads and stores, cache misses: callgrind with --dump-instr=yes --cache-sim=yes
    (its first-level cache is this machine's L1, its last level this machine's L2, so "L2 misses"
    are the lines brought from L3 or memory);
  - floating-point operations: each executed instruction's flops, from its mnemonic (objdump);
  - the phase of an address: the inline chain of its source (addr2line -i, the binary's -g debug
    information), the outermost frame in the engine's step (dem/engine_step.hpp: the pair loop,
    the wall loop, the sphere loop, finish_step) or in the neighbour lists (dem/neighbours.cpp and
    the engine's *_neighbours, *_pairs functions).
The machine's limits come from bench_machine's JSON (Google Benchmark): the bandwidth of a read
and of a read-modify-write at each working set, and the peak flop rate of this build's code.

  bench/roofline.py --binary B --callgrind F --perf-script F --machine F.json --bench-log F
"""
import argparse
import collections
import json
import os
import re
import subprocess
import sys

PHASES = ["pair contacts", "wall contacts", "spheres (damping, integration)", "wall sums, walls", "neighbour lists",
          "step set-up", "other"]
NEIGHBOUR_FUNCS = ("update_neighbours", "rebuild_neighbours", "refresh_neighbours", "rebuild_wall_pairs",
                   "index_pairs", "index_wall_pairs", "find_sphere_pairs", "find_wall_pairs", "index_by_sphere")


def step_line_ranges(source):
    """Line ranges of the phases in dem/engine_step.hpp, from the loops' marker comments."""
    lines = open(source, encoding="utf-8").read().split("\n")
    def find(text):
        for i, l in enumerate(lines, 1):
            if text in l:
                return i
        sys.exit(f"roofline.py: '{text}' not found in {source}: the markers of the step's phases moved")
    finish = find("void Engine::finish_step(")
    step = find("void Engine::step_impl(")
    pairs = find("// --- sphere–sphere contacts")
    walls = find("// --- sphere–wall contacts")
    spheres = find("// --- each sphere's loads")
    end = len(lines) + 1
    return [(finish - 1, step - 1, "wall sums, walls"), (step - 1, pairs, "step set-up"), (pairs, walls, "pair contacts"),
            (walls, spheres, "wall contacts"), (spheres, end, "spheres (damping, integration)")]


def phase_of(chain, ranges):
    """chain: [(function, file, line)] innermost first, as addr2line -i prints it."""
    for func, path, line in reversed(chain):  # outermost first
        if path.endswith("dem/engine_step.hpp"):
            for lo, hi, name in ranges:
                if lo < line <= hi:
                    return name
        if path.endswith("dem/neighbours.cpp") or any(f in func for f in NEIGHBOUR_FUNCS):
            return "neighbour lists"
        if "update_walls" in func:
            return "wall sums, walls"
    return "other"


def addr2line(binary, addrs):
    """{address: [(function, file, line)]}, innermost frame first."""
    addrs = sorted(addrs)
    text = "\n".join(hex(a) for a in addrs) + "\n"
    out = subprocess.run(["addr2line", "-i", "-f", "-C", "-a", "-e", binary], input=text, capture_output=True,
                         text=True, check=True).stdout.split("\n")
    result, cur, i = {}, None, 0
    while i < len(out):
        l = out[i]
        if l.startswith("0x") and re.fullmatch(r"0x[0-9a-f]+", l):
            cur = int(l, 16)
            result[cur] = []
            i += 1
            continue
        if cur is not None and i + 1 < len(out):
            func, loc = l, out[i + 1]
            m = re.match(r"(.*):(\d+)", loc)
            result[cur].append((func, m.group(1) if m else loc, int(m.group(2)) if m else 0))
            i += 2
            continue
        i += 1
    return result


def flops_table(binary):
    """{address: flops of one execution} for the binary's floating-point arithmetic instructions."""
    out = subprocess.run(["objdump", "-d", "--no-show-raw-insn", binary], capture_output=True, text=True,
                         check=True).stdout
    table = {}
    pat = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$")
    arith = re.compile(r"^v?(add|sub|mul|div|sqrt|min|max)(s|p)d$")
    fma = re.compile(r"^vf(n?)m(add|sub)(132|213|231)(s|p)d$")
    for line in out.split("\n"):
        m = pat.match(line)
        if not m:
            continue
        addr, mnem, ops = int(m.group(1), 16), m.group(2), m.group(3)
        width = 8 if "zmm" in ops else 4 if "ymm" in ops else 2
        a, f = arith.match(mnem), fma.match(mnem)
        if a:
            table[addr] = 1 if a.group(2) == "s" else width
        elif f:
            table[addr] = 2 * (1 if f.group(4) == "s" else width)
    return table


def read_callgrind(path, binary):
    """{address in `binary`: [costs]}, the costs of other objects (libraries the step calls) summed,
    and the event names, from a callgrind.out written with --dump-instr=yes (addresses are
    object-relative)."""
    events, npos = None, 1
    costs, elsewhere = {}, None
    last = [0, 0]
    ob_names, ob = {}, None
    skip_call_line = False
    for line in open(path, encoding="utf-8", errors="replace"):
        line = line.rstrip("\n")
        if line.startswith("events:"):
            events = line.split()[1:]
            continue
        if line.startswith("positions:"):
            npos = len(line.split()[1:])
            continue
        if line.startswith("ob="):
            m = re.match(r"ob=\((\d+)\)\s*(.*)", line)
            if m:
                if m.group(2):
                    ob_names[m.group(1)] = m.group(2)
                ob = ob_names.get(m.group(1), m.group(2))
            continue
        if line.startswith("cob="):
            m = re.match(r"cob=\((\d+)\)\s*(.*)", line)
            if m and m.group(2):
                ob_names[m.group(1)] = m.group(2)
            continue
        if not line or not (line[0] in "+-*" or line.startswith("0x") or line[0].isdigit()):
            if line.startswith("calls="):
                skip_call_line = True  # the next line is the call's inclusive cost: not this address's own
            continue
        parts = line.split()
        for k in range(min(npos, len(parts))):
            pos = parts[k]
            if pos.startswith("0x"):
                last[k] = int(pos, 16)
            elif pos[0] in "+-":
                last[k] += int(pos)
            elif pos != "*":
                last[k] = int(pos)
        if skip_call_line:
            skip_call_line = False
            continue
        vals = [int(v) for v in parts[npos:]]
        vals += [0] * (len(events) - len(vals))
        if ob == binary:
            cur = costs.get(last[0])
            costs[last[0]] = vals if cur is None else [x + y for x, y in zip(cur, vals)]
        else:
            elsewhere = vals if elsewhere is None else [x + y for x, y in zip(elsewhere, vals)]
    return costs, elsewhere or [0] * len(events), events


def symbol_addresses(binary):
    out = subprocess.run(["nm", "--defined-only", binary], capture_output=True, text=True, check=True).stdout
    syms = {}
    for line in out.split("\n"):
        parts = line.split()
        if len(parts) == 3:
            syms[parts[2]] = int(parts[0], 16)
    return syms


def read_perf(path, binary_name, syms):
    """{address in the binary: samples}, and the samples elsewhere (kernel, libraries)."""
    samples, elsewhere = collections.Counter(), 0
    for line in open(path, encoding="utf-8", errors="replace"):
        parts = line.split()
        # perf script -F ip,sym,symoff,dso --no-demangle:  ip  sym+0xoff  (dso)
        if len(parts) < 3:
            continue
        dso = parts[-1].strip("()")
        m = re.match(r"(.+)\+0x([0-9a-f]+)$", parts[1])
        if not dso.endswith(binary_name) or not m or m.group(1) not in syms:
            elsewhere += 1
            continue
        samples[syms[m.group(1)] + int(m.group(2), 16)] += 1
    return samples, elsewhere


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", required=True)
    ap.add_argument("--source", default="src/dem/engine_step.hpp")
    ap.add_argument("--callgrind", required=True)
    ap.add_argument("--perf-script", required=True)
    ap.add_argument("--machine", required=True, help="bench_machine --benchmark_format=json output")
    ap.add_argument("--perf-particle-steps", type=float, required=True, help="spheres × steps of the perf run")
    ap.add_argument("--callgrind-particle-steps", type=float, required=True, help="spheres × steps under callgrind")
    ap.add_argument("--perf-frequency", type=float, required=True, help="perf record's -F: samples per CPU second")
    ap.add_argument("--bench-ns", type=float, required=True, help="the bench's own measured ns per particle-step")
    a = ap.parse_args()

    ranges = step_line_ranges(a.source)
    cg, cg_elsewhere, events = read_callgrind(a.callgrind, os.path.abspath(a.binary))
    syms = symbol_addresses(a.binary)
    perf, perf_elsewhere = read_perf(a.perf_script, a.binary.split("/")[-1], syms)
    chains = addr2line(a.binary, set(cg) | set(perf))
    flops = flops_table(a.binary)

    ev = {e: i for i, e in enumerate(events)}
    need = ["Ir", "Dr", "Dw", "D1mr", "D1mw", "DLmr", "DLmw"]
    if any(e not in ev for e in need):
        sys.exit(f"roofline.py: callgrind events {events} lack one of {need} (run with --cache-sim=yes)")
    per = {p: collections.Counter() for p in PHASES}
    for addr, c in cg.items():
        p = phase_of(chains.get(addr, []), ranges)
        for e in need:
            per[p][e] += c[ev[e]]
        per[p]["flops"] += c[ev["Ir"]] * flops.get(addr, 0)
        per[p]["fp_instructions"] += c[ev["Ir"]] * (addr in flops)
    for e in need:
        per["other"][e] += cg_elsewhere[ev[e]]
    total_samples = sum(perf.values()) + perf_elsewhere
    for addr, n in perf.items():
        per[phase_of(chains.get(addr, []), ranges)]["samples"] += n
    per["other"]["samples"] += perf_elsewhere

    mach = json.load(open(a.machine))
    bw = collections.defaultdict(dict)
    peak = None
    for b in mach["benchmarks"]:
        name = b["name"].split("/")
        if name[0] == "BM_Flops":
            peak = b["flop/s"]
        elif len(name) == 2 and "bytes_per_second" in b:
            bw[name[0]][int(name[1])] = b["bytes_per_second"]

    ps = a.callgrind_particle_steps
    print(f"# Machine (one thread): peak {peak / 1e9:.2f} Gflop/s of this build's code; bandwidth [GB/s] by working set:")
    print("| working set [KiB] | " + " | ".join(sorted(bw)) + " |")
    print("|---|" + "---|" * len(bw))
    for kib in sorted(next(iter(bw.values()))):
        print(f"| {kib} | " + " | ".join(f"{bw[k][kib] / 1e9:.1f}" for k in sorted(bw)) + " |")
    print()
    print(f"# The step by phase, per particle-step ({a.perf_particle_steps:.3g} particle-steps sampled, {total_samples} samples;"
          f" the bench measured {a.bench_ns:.1f} ns per particle-step; 'other' holds the run's set-up in time,"
          f" only the step's own allocations in the counts)")
    print("| phase | time [ns] | share | instructions | flops | flops per FP instruction | loads + stores | L1 misses | L2 misses (64 B lines) |"
          " flop/s [G] | of peak | bytes past L2 / ns [GB/s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    ns_of_sample = 1e9 / a.perf_frequency / a.perf_particle_steps
    ns_per_ps = sum(per[p]["samples"] for p in PHASES if p != "other") * ns_of_sample
    for p in PHASES:
        c = per[p]
        t = c["samples"] * ns_of_sample
        share = t / ns_per_ps
        ir, fl = c["Ir"] / ps, c["flops"] / ps
        ls = (c["Dr"] + c["Dw"]) / ps
        l1 = (c["D1mr"] + c["D1mw"]) / ps
        l2 = (c["DLmr"] + c["DLmw"]) / ps
        rate = fl / t if t > 0 else 0.0  # flops per ns = Gflop/s
        fpi = c["fp_instructions"] / ps
        print(f"| {p} | {t:.1f} | {100 * share:.1f} % | {ir:.0f} | {fl:.0f} | {fl / fpi if fpi else 0:.2f} | {ls:.0f} | {l1:.1f} | {l2:.2f} |"
              f" {rate:.2f} | {100 * rate * 1e9 / peak:.0f} % | {64 * l2 / t if t > 0 else 0:.2f} |")
    tot = collections.Counter()
    for p in PHASES:
        tot.update(per[p])
    t = a.bench_ns  # the whole step, as the bench timed it
    fl = tot["flops"] / ps
    print(f"| the step (the bench's time) | {t:.1f} | | {tot['Ir'] / ps:.0f} | {fl:.0f} |"
          f" {tot['flops'] / tot['fp_instructions']:.2f} |"
          f" {(tot['Dr'] + tot['Dw']) / ps:.0f} | {(tot['D1mr'] + tot['D1mw']) / ps:.1f} |"
          f" {(tot['DLmr'] + tot['DLmw']) / ps:.2f} | {fl / t:.2f} | {100 * fl / t * 1e9 / peak:.0f} % |"
          f" {64 * (tot['DLmr'] + tot['DLmw']) / ps / t:.2f} |")
    print(f"\ninstructions per ns (IPC × GHz): {tot['Ir'] / ps / t:.2f}")


if __name__ == "__main__":
    main()
