#!/usr/bin/env python3
"""Draw the held-out benchmark's distributions and write its summary table, from the JSON files of
`singularis sim --family F --json FILE` (docs/method.md, "The held-out benchmark").

  benchmark-<family>.png   one figure per family: box plots per law of the final error, the max
                           error to the path, the largest torque step over the run's noise floor
                           (the clean limit, 3x, dashed) and the saturated cycles (box: p25-p75,
                           whiskers: p5-p95, points: the paths beyond them);
  benchmark-failures.png   the failure rate of every law on every family (numbers in the cells);
  --summary FILE           a Markdown table per family: law, failure rate (by criterion), clean
                           paths, p50 / p95 / worst of worst step / floor, and where the worst step
                           of the worst path was.

Usage:
  python3 tools/plot_benchmark.py --out docs/figures --summary docs/benchmark/summary.md docs/benchmark/*.json

Every family of every file is drawn (a file may hold several). Exit status: 0 done, 2 a file that
is not a benchmark JSON (nothing drawn). Only the standard library, numpy and matplotlib (Debian's
python3-numpy, python3-matplotlib) are used; the Agg backend draws without a display.
"""

import argparse
import json
import math
import os
import sys

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as _import_error:
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from debian_python import reexec_or_raise

    reexec_or_raise(__name__, "plot_benchmark.py", _import_error)

CLEAN_MULTIPLE = 3.0


def load(paths):
    """[(family dict, controllers)] from the files; SystemExit(2) on a file that is not one."""
    out = []
    for p in paths:
        try:
            with open(p) as f:
                j = json.load(f)
            for fam in j["families"]:
                out.append((fam, j["controllers"]))
        except (OSError, ValueError, KeyError, TypeError) as e:
            print("plot_benchmark.py: %s: not a benchmark JSON (%s)" % (p, e), file=sys.stderr)
            sys.exit(2)
    return out


def column(fam, law, key):
    vals = []
    for rec in fam["path_records"]:
        r = rec["runs"][law]
        if key == "ratio":
            v = r["worst_over_floor"]
        elif key == "worst":
            v = r["worst_step"]["value"]
        else:
            v = r[key]
        if v is not None:
            vals.append(float(v))
    return vals


def draw_family(fam, laws, out_dir):
    panels = [("final_position_error_mm", "final error [mm]", "log", 1.0, "failure: >= 1 mm"),
              ("max_position_error_mm", "max error to the path [mm]", "log", None, None),
              ("ratio", "largest torque step / noise floor", "log", CLEAN_MULTIPLE, "clean: <= 3x"),
              ("saturated_cycles", "saturated cycles", "symlog", None, None)]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 4.2))
    for ax, (key, label, scale, line, line_label) in zip(axes, panels):
        data = [column(fam, law, key) for law in laws]
        positive = [[max(v, 1e-6) for v in d] if scale == "log" else d for d in data]
        ax.boxplot([d if d else [float("nan")] for d in positive], whis=(5, 95), showfliers=True,
                   flierprops={"markersize": 3, "alpha": 0.5})
        ax.set_xticks(range(1, len(laws) + 1))
        ax.set_xticklabels(laws, rotation=40, ha="right")
        if scale == "symlog":
            ax.set_yscale("symlog", linthresh=1.0)
            ax.set_ylim(bottom=-0.5)
        else:
            ax.set_yscale(scale)
        if line is not None:
            ax.axhline(line, color="tab:red", linestyle="--", linewidth=1, label=line_label)
            ax.legend(loc="upper right", fontsize=8)
        ax.set_title(label, fontsize=10)
        ax.grid(True, which="both", axis="y", alpha=0.3)
    n = len(fam["path_records"])
    fig.suptitle("%s: %s set, %d paths (around %s), every law" % (fam["family"], fam["set"], n, fam["base"]))
    fig.tight_layout()
    path = os.path.join(out_dir, "benchmark-%s.png" % fam["family"])
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def draw_failures(fams, out_dir):
    laws = []
    for fam, ls in fams:
        for law in ls:
            if law not in laws:
                laws.append(law)
    names = [fam["family"] for fam, _ in fams]
    rate = np.full((len(names), len(laws)), np.nan)
    for i, (fam, ls) in enumerate(fams):
        for law in ls:
            rate[i, laws.index(law)] = 100.0 * fam["summary"][law]["failure_rate"]
    fig, ax = plt.subplots(figsize=(1.3 * len(laws) + 2.5, 0.55 * len(names) + 1.8))
    im = ax.imshow(rate, cmap="Reds", vmin=0, vmax=100, aspect="auto")
    for i in range(len(names)):
        for k in range(len(laws)):
            if not math.isnan(rate[i, k]):
                ax.text(k, i, "%.0f %%" % rate[i, k], ha="center", va="center",
                        color="white" if rate[i, k] > 60 else "black", fontsize=9)
    ax.set_xticks(range(len(laws)))
    ax.set_xticklabels(laws)
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels(names)
    fig.colorbar(im, ax=ax, label="failure rate [%]")
    ax.set_title("failure rate per family and law (%s set)" % fams[0][0]["set"])
    fig.tight_layout()
    path = os.path.join(out_dir, "benchmark-failures.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fmt(v):
    return "–" if v is None else "%.3g" % v


def summary(fams):
    lines = ["Per family and law: failure rate (saturated / final >= 1 mm / stall / non-finite), clean paths "
             "(largest step within 3x the run's floor), the largest step over the floor (p50 / p95 / worst), "
             "and the worst path's largest step with where it was. Written by tools/plot_benchmark.py from "
             "the JSON files named.", ""]
    for fam, laws in fams:
        g = fam["generator"]
        lines.append("### %s (%s paths %d–%d, around %s)" % (fam["family"], fam["set"], fam["first"],
                                                           fam["first"] + fam["paths"] - 1, fam["base"]))
        lines.append("")
        lines.append("Desired path inside the region on %d of %d paths, near it on %d; %d draws rejected; "
                     "%.0f s wall, %.0f s CPU." % (g["inside"], fam["paths"], g["near"], g["rejected"],
                                                   fam["generate_seconds"] + fam["run_seconds"], fam["cpu_seconds"]))
        lines.append("")
        lines.append("| law | failure rate | sat / final / stall / non-finite | clean | worst Δτ / floor p50 / p95 / worst "
                     "| worst Δτ N·m (floor) | where |")
        lines.append("|---|---|---|---|---|---|---|")
        for law in laws:
            s = fam["summary"][law]
            fb = s["failed_by"]
            q = s["worst_over_floor"]
            w = s["worst"]["step"]
            rec = next(r for r in fam["path_records"] if r["index"] == s["worst"]["path"])["runs"][law]
            place = w["where"] + (" " + w["region"] if w["region"] else "") + \
                ("" if w["cycles_after"] is None else " +%d" % w["cycles_after"])
            lines.append("| %s | %.3g %% | %d / %d / %d / %d | %d/%d | %s / %s / %s | %s (%s) | path %d: %s, j%d, %.3f s |" % (
                law, 100.0 * s["failure_rate"], fb["saturated"], fb["final"], fb["stall"], fb["non_finite"],
                s["clean"], s["paths"], fmt(q["p50"]) if q["n"] else "–", fmt(q["p95"]) if q["n"] else "–",
                fmt(q["max"]) if q["n"] else "–", fmt(w["value"]), fmt(rec["floor"]), s["worst"]["path"], place,
                w["joint"], w["t"]))
        lines.append("")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+", help="JSON files of singularis sim --family")
    ap.add_argument("--out", default=None, help="directory for the PNGs (default: none drawn)")
    ap.add_argument("--summary", default=None, help="write the summary tables (Markdown) here")
    a = ap.parse_args()
    fams = load(a.files)
    if a.out:
        os.makedirs(a.out, exist_ok=True)
        for fam, laws in fams:
            print(draw_family(fam, laws, a.out))
        print(draw_failures(fams, a.out))
    text = summary(fams)
    if a.summary:
        with open(a.summary + ".tmp", "w") as f:
            f.write(text)
        os.replace(a.summary + ".tmp", a.summary)
    else:
        print(text)


if __name__ == "__main__":
    main()
