#!/usr/bin/env python3
# Copyright (c) hitask contributors. BSD-3-Clause.
"""Log-log plot and table of the workcell cycle against the number of joints.

Reads the JSON of hitask_bench_resolver (--benchmark_format=json, any number of repetitions)
for the benchmarks full_cycle/workcell[_coupled]_N/<backend>[/<variant>...], takes per benchmark the median
over the repetitions of the cycle's median and p99, fits the growth exponent (least-squares
slope of log time against log joints) per backend and variant, writes the plot and prints a
Markdown table.

  bench/plot_workcell.py RESULT.json [--out docs/img/workcell_growth.png]
"""
import argparse
import json
import math
import re
import statistics
import sys
from collections import defaultdict


def load(path):
    with open(path) as f:
        data = json.load(f)
    runs = defaultdict(lambda: {"median": [], "p99": []})
    pattern = re.compile(
        r"^full_cycle/workcell_(coupled_)?(\d+)/([a-z_]+)((?:/[a-z_]+)*?)(?:/iterations:\d+)?$")
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate":
            continue
        match = pattern.match(b.get("run_name", b["name"]))
        if not match or "cycle_median_ns" not in b:
            continue
        arms = int(match.group(2))
        series = ("coupled " if match.group(1) else "") + match.group(3) + (match.group(4) or "")
        runs[(series, arms)]["median"].append(b["cycle_median_ns"] / 1e3)
        runs[(series, arms)]["p99"].append(b["cycle_p99_ns"] / 1e3)
    table = defaultdict(dict)  # series -> arms -> (median, p99) in us
    for (series, arms), values in runs.items():
        table[series][arms] = (statistics.median(values["median"]), statistics.median(values["p99"]))
    return table


def slope(points):
    if len(points) < 2:
        return float("nan")
    xs = [math.log(7 * a) for a, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    den = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / den


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("result")
    parser.add_argument("--out", default="docs/img/workcell_growth.png")
    args = parser.parse_args()
    table = load(args.result)
    if not table:
        sys.exit(f"{args.result}: no full_cycle/workcell_N benchmarks found")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    # The dense_form variants are comparisons for the table, not series of their own.
    for series in sorted(s for s in table if not s.endswith("/dense_form")):
        arms = sorted(table[series])
        joints = [7 * a for a in arms]
        line = ax.loglog(joints, [table[series][a][0] for a in arms], "o-", label=f"{series} median")
        ax.loglog(joints, [table[series][a][1] for a in arms], "x--", color=line[0].get_color(),
                  label=f"{series} p99")
    ax.axhline(500, color="grey", lw=0.8, ls=":")
    ax.axhline(1000, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("joints (7 per arm)")
    ax.set_ylabel("full cycle, us")
    ax.set_title("workcell_lbr4_N: cycle against joints")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)

    arms_all = sorted({a for s in table.values() for a in s})
    print("| series | " + " | ".join(f"N = {a}" for a in arms_all) + " | exponent (median) | exponent (p99) |")
    print("|---|" + "---|" * (len(arms_all) + 2))
    for series in sorted(table):
        cells = []
        for a in arms_all:
            v = table[series].get(a)
            cells.append(f"{v[0]:,.1f} / {v[1]:,.1f}" if v else "")
        med = slope([(a, table[series][a][0]) for a in sorted(table[series])])
        p99 = slope([(a, table[series][a][1]) for a in sorted(table[series])])
        print(f"| {series} | " + " | ".join(cells) + f" | {med:.2f} | {p99:.2f} |")


if __name__ == "__main__":
    main()
