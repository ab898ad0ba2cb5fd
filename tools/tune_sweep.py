#!/usr/bin/env python3
"""The tuning sweep of issue 21, item 4: every law's constants chosen by one procedure on `train`.

For one robot and each law named, runs every configuration of the law's grid (GRIDS below: three
values of each of the law's three constants, 27 configurations; dls, which has two, five of each,
25) on the same train paths of the robot's three families,

  singularis sim --family F1,F2,F3 --set train --first FIRST --paths N --controllers LAW
                 --law-set NAME=VALUE,... --jobs J --json TMP

(every swept constant is set explicitly, so a configuration's result does not depend on the shipped
defaults), pools the paths of the three families and scores each configuration by one objective,
the same for every law, compared in this order (lexicographic, smaller is better):

  1. the failures (a saturated cycle, a final error of 1 mm or more, a stall, a non-finite torque:
     the benchmark's definition, components/sim/benchmark.hpp);
  2. the p95 over the paths of the largest torque step over the run's noise floor;
  3. the p95 of the final position error.

Percentiles are nearest rank (the ceil(q n)-th smallest), as in the benchmark. The configuration with
the smallest score is chosen. Only `train` paths are run (the option is not offered): test paths are
reported by the benchmark, never tuned on.

Writes a JSON file (per law: the grid, every configuration's score with per-family failures, the
chosen one) and prints a Markdown table per law (every configuration, best first). With --cache DIR
each configuration's benchmark JSON is kept there and reused by a rerun with the same command.

Usage:
  python3 tools/tune_sweep.py --robot puma --laws paper,paper-replan,blend,dls,reduced-null \\
      --paths 10 --jobs 2 --json docs/tuning/puma.json --markdown docs/tuning/puma.md
Exit status: 0 done, 1 a run failed, 2 usage error. Standard library only.
"""

import argparse
import hashlib
import itertools
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
DEFAULT_SIM = os.path.join(REPO, "build", "bin", "singularis")

ROBOT_FAMILIES = {
    "puma": ["puma-wrist", "puma-elbow", "puma-shoulder"],
    "ur5e": ["ur5e-wrist", "ur5e-elbow", "ur5e-shoulder"],
}

# The grids: per law, its constants (ControllerConfig field names, controller.hpp) and three values
# each, the shipped value and a factor of 2 to 4 either side (dls: five values of its two).
TYPE1 = ("type1_gain", [400.0, 1600.0, 6400.0])  # 1/s² per m² of the factor
TYPE2 = ("type2_gain", [400.0, 1600.0, 6400.0])  # 1/s²
GRIDS = {
    "paper": [TYPE1, TYPE2, ("exit_damping_time", [0.1, 0.2, 0.4])],
    "paper-replan": [TYPE1, TYPE2, ("exit_damping_time", [0.1, 0.2, 0.4])],
    "reduced-null": [TYPE1, TYPE2, ("type1_exit_margin", [0.1, 0.25, 0.5])],
    "blend": [TYPE1, TYPE2, ("blend_width", [0.25, 0.5, 0.75])],
    "dls": [("dls_epsilon", [0.005, 0.01, 0.02, 0.04, 0.08]), ("dls_lambda_max2", [0.005, 0.01, 0.02, 0.04, 0.08])],
}
SHIPPED = {  # the values before this sweep (controller.hpp), marked in the tables
    "type1_gain": 1600.0,
    "type2_gain": 6400.0,
    "exit_damping_time": 0.2,
    "type1_exit_margin": 0.25,
    "blend_width": 0.5,
    "dls_epsilon": 0.02,
    "dls_lambda_max2": 0.02,
}


def nearest_rank(values, q):
    v = sorted(values)
    if not v:
        return 0.0
    return v[max(0, math.ceil(q * len(v)) - 1)]


def fmt(x):
    return "%g" % x


def run_config(args, law, config):
    sets = ",".join("%s=%s" % (k, fmt(v)) for k, v in config)
    cmd = [args.sim, "sim", "--family", ",".join(ROBOT_FAMILIES[args.robot]), "--set", "train", "--first",
           str(args.first), "--paths", str(args.paths), "--controllers", law, "--law-set", sets, "--jobs",
           str(args.jobs)]
    cached = None
    if args.cache:
        os.makedirs(args.cache, exist_ok=True)
        cached = os.path.join(args.cache, hashlib.sha1(" ".join(cmd[1:]).encode()).hexdigest()[:16] + ".json")
        if os.path.exists(cached):
            with open(cached) as f:
                return cmd, json.load(f)
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "r.json")
        p = subprocess.run(cmd + ["--json", out], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if p.returncode != 0:
            sys.stderr.write("tune_sweep: %s failed (%d):\n%s" % (" ".join(cmd), p.returncode, p.stderr))
            sys.exit(1)
        with open(out) as f:
            data = json.load(f)
    if cached:
        with open(cached + ".tmp", "w") as f:
            json.dump(data, f)
        os.replace(cached + ".tmp", cached)
    return cmd, data


def score(data, law):
    fails, wof, final, per_family = 0, [], [], {}
    for fam in data["families"]:
        nf = 0
        for rec in fam["path_records"]:
            r = rec["runs"][law]
            nf += 1 if r["failed"] else 0
            w = r.get("worst_over_floor")
            wof.append(w if isinstance(w, (int, float)) and math.isfinite(w) else math.inf)
            e = r.get("final_position_error_mm")
            final.append(e if isinstance(e, (int, float)) and math.isfinite(e) else math.inf)
        per_family[fam["family"]] = nf
        fails += nf
    return {
        "failures": fails,
        "paths": len(wof),
        "failures_by_family": per_family,
        "p95_worst_over_floor": nearest_rank(wof, 0.95),
        "p95_final_error_mm": nearest_rank(final, 0.95),
    }


def key(s):
    return (s["failures"], s["p95_worst_over_floor"], s["p95_final_error_mm"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sim", default=DEFAULT_SIM)
    ap.add_argument("--robot", required=True, choices=sorted(ROBOT_FAMILIES))
    ap.add_argument("--laws", default="paper,paper-replan,blend,dls,reduced-null")
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--paths", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json")
    ap.add_argument("--markdown")
    ap.add_argument("--cache")
    args = ap.parse_args()
    laws = args.laws.split(",")
    for law in laws:
        if law not in GRIDS:
            ap.error("no grid for law '%s' (grids: %s)" % (law, ", ".join(GRIDS)))
    if not os.access(args.sim, os.X_OK):
        ap.error("%s is not an executable" % args.sim)

    result = {"robot": args.robot, "families": ROBOT_FAMILIES[args.robot], "set": "train", "first": args.first,
              "paths_per_family": args.paths,
              "objective": "lexicographic: failures, then p95 of worst step / floor, then p95 final error (mm)",
              "laws": {}}
    md = []
    for law in laws:
        grid = GRIDS[law]
        names = [n for n, _ in grid]
        rows = []
        for values in itertools.product(*[v for _, v in grid]):
            config = list(zip(names, values))
            cmd, data = run_config(args, law, config)
            s = score(data, law)
            s["config"] = dict(config)
            rows.append(s)
            sys.stderr.write("  %s %s: %d failures, p95 step/floor %.3g, p95 final %.3g mm\n" %
                             (law, " ".join("%s=%s" % (k, fmt(v)) for k, v in config), s["failures"],
                              s["p95_worst_over_floor"], s["p95_final_error_mm"]))
        rows.sort(key=key)
        shipped = next((r for r in rows if all(r["config"][n] == SHIPPED[n] for n in names)), None)
        result["laws"][law] = {"grid": {n: v for n, v in grid}, "configurations": rows, "chosen": rows[0]["config"],
                               "shipped": shipped["config"] if shipped else None,
                               "command": " ".join(cmd[1:cmd.index("--law-set")]) + " --law-set ... --json F"}
        md.append("### %s, %s (train paths %d-%d of %s)\n" %
                  (law, args.robot, args.first, args.first + args.paths - 1, ", ".join(ROBOT_FAMILIES[args.robot])))
        md.append("| rank | " + " | ".join(names) + " | failures (" + " / ".join(ROBOT_FAMILIES[args.robot]) +
                  ") | p95 Δτ/floor | p95 final mm |")
        md.append("|---" * (len(names) + 4) + "|")
        for i, r in enumerate(rows):
            mark = " (chosen)" if i == 0 else ""
            mark += " (shipped before)" if r is shipped else ""
            md.append("| %d%s | %s | %d of %d (%s) | %.3g | %.3g |" %
                      (i + 1, mark, " | ".join(fmt(r["config"][n]) for n in names), r["failures"], r["paths"],
                       " / ".join(str(r["failures_by_family"][f]) for f in ROBOT_FAMILIES[args.robot]),
                       r["p95_worst_over_floor"], r["p95_final_error_mm"]))
        md.append("")
    text = "\n".join(md)
    print(text)
    if args.markdown:
        with open(args.markdown + ".tmp", "w") as f:
            f.write(text)
        os.replace(args.markdown + ".tmp", args.markdown)
    if args.json:
        with open(args.json + ".tmp", "w") as f:
            json.dump(result, f, indent=1)
            f.write("\n")
        os.replace(args.json + ".tmp", args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
