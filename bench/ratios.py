#!/usr/bin/env python3
"""Per-quantity medians and KDL/Singularis ratios from bench_model's JSON output.

Usage (stdlib only):
  build/bin/bench_model --benchmark_repetitions=10 --benchmark_report_aggregates_only=true \
      --benchmark_format=json | python3 bench/ratios.py
  python3 bench/ratios.py results.json [--cpu] [--check]

Reads the "median" aggregates (or, without repetitions, the median of the plain runs) of
BM_Singularis_<Quantity> and BM_KDL_<Quantity>, and prints both wall and CPU time. The goals
of issue 2 (every quantity at least 3x faster than KDL, the full model update under 2 us median)
are judged on wall time, or on CPU time with --cpu (steadier on a busy machine). --check exits
with status 1 if a goal is missed.
"""

import argparse
import json
import statistics
import sys

GOAL_RATIO = 3.0
GOAL_FULL_UPDATE_NS = 2000.0
TO_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def medians(benchmarks, key):
    """{(library, quantity): median time in ns}."""
    aggregates, plain = {}, {}
    for b in benchmarks:
        name = b.get("run_name", b["name"])
        parts = name.split("_", 2)
        if len(parts) != 3 or parts[0] != "BM":
            continue
        library, quantity = parts[1], parts[2]
        t = b[key] * TO_NS[b.get("time_unit", "ns")]
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                aggregates[(library, quantity)] = t
        else:
            plain.setdefault((library, quantity), []).append(t)
    result = {k: statistics.median(v) for k, v in plain.items()}
    result.update(aggregates)
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file", nargs="?", help="JSON from --benchmark_format=json (default: stdin)")
    parser.add_argument("--cpu", action="store_true", help="judge the goals on CPU time, not wall time")
    parser.add_argument("--check", action="store_true", help="exit 1 if a goal is missed")
    args = parser.parse_args()

    try:
        if args.file:
            with open(args.file, encoding="utf-8") as f:
                report = json.load(f)
        else:
            report = json.load(sys.stdin)
    except (OSError, json.JSONDecodeError) as e:
        print(f"ratios.py: cannot read benchmark JSON from {args.file or 'stdin'}: {e}", file=sys.stderr)
        return 2

    judged = "cpu_time" if args.cpu else "real_time"
    times = {key: medians(report.get("benchmarks", []), key) for key in ("real_time", "cpu_time")}
    quantities = []
    for _, quantity in times["real_time"]:
        if quantity not in quantities:
            quantities.append(quantity)

    def fmt(t):
        return "-" if t is None else f"{t:.0f}"

    print(f"{'':<12} {'---------- wall time (ns) ----------':>36} {'---------- CPU time (ns) -----------':>37}")
    print(f"{'quantity':<12} {'Singularis':>11} {'KDL':>9} {'KDL/Sing.':>14} {'Singularis':>12} {'KDL':>9} {'KDL/Sing.':>14}"
          f"  goal ({'CPU' if args.cpu else 'wall'} time)")
    missed = []
    for quantity in quantities:
        row = f"{quantity:<12}"
        notes = []
        for key, first_width in (("real_time", 11), ("cpu_time", 12)):
            s = times[key].get(("Singularis", quantity))
            k = times[key].get(("KDL", quantity))
            ratio = f"{k / s:.2f}x" if s and k else "-"
            row += f" {fmt(s):>{first_width}} {fmt(k):>9} {ratio:>14}"
            if key == judged and s and k:
                if k / s < GOAL_RATIO:
                    notes.append(f"ratio below {GOAL_RATIO:g}x")
                if quantity == "FullUpdate" and s >= GOAL_FULL_UPDATE_NS:
                    notes.append(f"not under {GOAL_FULL_UPDATE_NS / 1e3:g} us")
        missed += [f"{quantity}: {n}" for n in notes]
        print(row + "  " + ("; ".join(notes) if notes else "met"))
    print("medians of the repetitions; goals: KDL/Singularis >= 3x for every quantity, FullUpdate < 2 us")
    if args.check and missed:
        print("goals missed: " + ", ".join(missed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
