#!/usr/bin/env python3
"""Friction-handling evaluation on seeded variants of the shipped scenarios (issue 21, item 3).

A private, quick benchmark for the friction compensation, the disturbance observer and the velocity
estimate, until the project's held-out benchmark (scenario families, train/test seeds) is the
reference. For every family, seed, noise level, controller configuration and law it writes a
variant scenario file (the shipped scenario with its goal moved, its duration changed and
optionally a payload), runs

  singularis sim --scenario VARIANT.xml --controller LAW --noise N --seed S --csv C --json J [ARGS]

and computes from the per-cycle CSV (every cycle, inside the regions too):
  worst     the largest per-cycle torque step max_k ||tau_k - tau_(k-1)||_inf, N m, with its joint,
            time and where it is (inside a region, at an event, outside);
  floor     the p99 of ||tau_k - tau_(k-1)||_inf over the quiet cycles: every cycle except the first
            and those within 20 cycles of a region entry or exit or a re-plan (inside regions too);
  final     the final position error, mm; sat: saturated cycles; ttg: time to goal, s (from --json).

Variants (seeded by family and seed): the goal moved by 5-25 mm along one of +-x, +-y, +-z, the
move's duration 2-10 s, the payload 0-1 kg 0.1 m out on the tool axis (--payload random) or fixed.
Seed sets: `--seeds train` (0-19, used for the design choices) and `--seeds report` (1000-1019,
used for the reported figures), or a range A-B.

Usage:
  python3 tools/friction_eval.py [--sim build/bin/singularis] [--families puma-wrist,...]
      [--laws paper,blend] [--noise 0,0.5,1] [--seeds train|report|A-B] [--payload 0|random|M]
      [--config NAME=ARGS]... [--jobs 2] [--json OUT.json] [--shipped]

  --config NAME=ARGS: a configuration, ARGS passed to `singularis sim` (e.g.
  old="--friction-handling intent"), after optional leading words sensors:ATTR=VALUE (set on the
  variant's <sensors> element, e.g. sensors:bandwidth=80) and NAME=VALUE (environment of the run);
  default: one configuration "default" with no ARGS.
  --shipped: the shipped goal and duration (no variants), one run per seed (noise seeds).

Prints one table row per (family, config, law, noise): worst step max and p95 over the variants,
floor median and worst, final error p95 and worst, saturated variants, time to goal median, and
where the worst step was. Only the standard library.
"""

import argparse
import concurrent.futures
import csv
import json
import math
import os
import random
import shlex
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
SCEN = os.path.join(REPO, "deploy", "scenarios")

FAMILIES = {
    "puma-wrist": "wrist-crossing",
    "puma-elbow": "elbow-retraction",
    "puma-shoulder": "shoulder-crossing",
    "ur5e-wrist": "ur5e-wrist-crossing",
    "ur5e-elbow": "ur5e-elbow-retraction",
}
AXES = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
EVENT_WINDOW = 20  # cycles around an entry, exit or re-plan left out of the floor


def variant_params(family, seed, payload_mode, shipped):
    rng = random.Random("%s/%d" % (family, seed))
    axis = rng.choice(AXES)
    mag = rng.uniform(0.005, 0.025)
    duration = rng.uniform(2.0, 10.0)
    if payload_mode == "random":
        payload = rng.uniform(0.0, 1.0)
    else:
        payload = float(payload_mode)
    if shipped:
        return {"offset": (0.0, 0.0, 0.0), "duration": None, "payload": payload}
    return {"offset": tuple(mag * a for a in axis), "duration": duration, "payload": payload}


def write_variant(family, params, path, sensors=None):
    base = os.path.join(SCEN, FAMILIES[family] + ".xml")
    tree = ET.parse(base)
    root = tree.getroot()
    root.set("name", "%s-variant" % FAMILIES[family])
    robot = root.find("robot")
    if robot is not None:
        u = robot.get("urdf")
        if not u.startswith("/"):
            robot.set("urdf", os.path.normpath(os.path.join(SCEN, u)))
    moves = root.findall("move")
    last = moves[-1]
    p = [float(x) for x in last.get("position").split()]
    p = [a + b for a, b in zip(p, params["offset"])]
    last.set("position", " ".join("%.9f" % x for x in p))
    if params["duration"] is not None:
        last.set("duration", "%.3f" % params["duration"])
    for k, v in (sensors or {}).items():  # sensor attributes of a configuration (e.g. bandwidth)
        root.find("sensors").set(k, v)
    for old in root.findall("payload"):
        root.remove(old)
    if params["payload"] > 0.0:
        el = ET.Element("payload", {"mass": "%.4f" % params["payload"], "com": "0 0 0.1"})
        idx = list(root).index(root.find("initial"))
        root.insert(idx, el)
    tree.write(path)


def analyse_csv(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        head = next(r)
        rows = [list(map(float, row)) for row in r]
    tau_idx = [i for i, h in enumerate(head) if h.startswith("tau")]
    in_idx = [i for i, h in enumerate(head) if h.startswith("in_")]
    rep = head.index("replanned")
    n = len(rows)
    events = set()
    for k in range(1, n):
        if any(rows[k][i] != rows[k - 1][i] for i in in_idx) or rows[k][rep] > 0.5:
            events.add(k)
    near = [False] * n
    for k in events:
        for j in range(max(0, k - EVENT_WINDOW), min(n, k + EVENT_WINDOW + 1)):
            near[j] = True
    steps, quiet = [], []
    worst = (0.0, 0, 0.0, "")
    for k in range(1, n):
        d = [abs(rows[k][i] - rows[k - 1][i]) for i in tau_idx]
        s = max(d)
        steps.append(s)
        inside = any(rows[k][i] > 0.5 for i in in_idx)
        if not near[k]:
            quiet.append(s)
        if s > worst[0]:
            where = "event" if near[k] else ("inside" if inside else "outside")
            worst = (s, d.index(s) + 1, rows[k][0], where)
    quiet.sort()
    floor = quiet[min(len(quiet) - 1, int(math.ceil(0.99 * len(quiet))) - 1)] if quiet else float("nan")
    return {"worst": worst[0], "worst_joint": worst[1], "worst_t": worst[2], "worst_where": worst[3], "floor": floor}


def run_one(job):
    sim, family, seed, law, noise, cfg_name, cfg_args, payload_mode, shipped = job
    params = variant_params(family, seed, payload_mode, shipped)
    with tempfile.TemporaryDirectory(prefix="friction_eval_") as d:
        words = shlex.split(cfg_args)
        sensors = {}
        while words and words[0].startswith("sensors:"):  # sensors:NAME=VALUE: a <sensors> attribute
            k, _, v = words.pop(0)[len("sensors:"):].partition("=")
            sensors[k] = v
        xml = os.path.join(d, "v.xml")
        write_variant(family, params, xml, sensors)
        c, j = os.path.join(d, "r.csv"), os.path.join(d, "r.json")
        env = dict(os.environ)
        while words and not words[0].startswith("-") and "=" in words[0]:  # leading NAME=VALUE: environment
            k, _, v = words.pop(0).partition("=")
            env[k] = v
        cmd = [sim, "sim", "--scenario", xml, "--controller", law, "--noise", str(noise), "--seed", str(seed + 1),
               "--csv", c, "--json", j] + words
        p = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if p.returncode != 0:
            return {"error": p.stderr.strip(), "cmd": " ".join(cmd)}
        with open(j) as f:
            m = json.load(f)
        a = analyse_csv(c)
    a.update({"family": family, "seed": seed, "law": law, "noise": noise, "config": cfg_name, "params": params,
              "final": m["final_position_error_mm"], "max_err": m["max_position_error_mm"],
              "sat": m["saturated_cycles"], "ttg": m["time_to_goal_s"]})
    return a


def pct(v, p):
    v = sorted(v)
    if not v:
        return float("nan")
    return v[min(len(v) - 1, max(0, int(math.ceil(p * len(v))) - 1))]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sim", default=os.path.join(REPO, "build", "bin", "singularis"))
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--laws", default="paper,blend")
    ap.add_argument("--noise", default="0,0.5,1")
    ap.add_argument("--seeds", default="train")
    ap.add_argument("--payload", default="0")
    ap.add_argument("--config", action="append", default=[])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json")
    ap.add_argument("--shipped", action="store_true")
    a = ap.parse_args()
    if a.seeds == "train":
        seeds = list(range(0, 20))
    elif a.seeds == "report":
        seeds = list(range(1000, 1020))
    else:
        lo, hi = a.seeds.split("-")
        seeds = list(range(int(lo), int(hi) + 1))
    configs = []
    for c in a.config or ["default="]:
        name, _, args = c.partition("=")
        configs.append((name, args))
    families = a.families.split(",")
    for f in families:
        if f not in FAMILIES:
            sys.exit("unknown family %s (valid: %s)" % (f, ", ".join(FAMILIES)))
    jobs = [(a.sim, f, s, law, float(nz), cn, ca, a.payload, a.shipped) for f in families for cn, ca in configs
            for law in a.laws.split(",") for nz in a.noise.split(",") for s in seeds]
    results = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        for r in ex.map(run_one, jobs):
            if "error" in r:
                sys.exit("run failed: %s\n%s" % (r["cmd"], r["error"]))
            results.append(r)
    print("| family | config | law | noise | worst max (j, where) | worst p95 | floor p50 | floor max | "
          "final p95 mm | final max mm | max err p50 mm | max err max mm | sat runs | ttg p50 s | no goal |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for f in families:
        for cn, _ in configs:
            for law in a.laws.split(","):
                for nz in a.noise.split(","):
                    rs = [r for r in results if r["family"] == f and r["config"] == cn and r["law"] == law
                          and r["noise"] == float(nz)]
                    w = max(rs, key=lambda r: r["worst"])
                    ttg = [r["ttg"] for r in rs if r["ttg"] is not None]
                    print("| %s | %s | %s | %s | %.2f (j%d, %s, s%d) | %.2f | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f | %d | %s | %d |" % (
                        f, cn, law, nz, w["worst"], w["worst_joint"], w["worst_where"], w["seed"],
                        pct([r["worst"] for r in rs], 0.95), pct([r["floor"] for r in rs], 0.5),
                        max(r["floor"] for r in rs), pct([r["final"] for r in rs], 0.95),
                        max(r["final"] for r in rs), pct([r["max_err"] for r in rs], 0.5),
                        max(r["max_err"] for r in rs), sum(1 for r in rs if r["sat"] > 0),
                        "%.2f" % pct(ttg, 0.5) if ttg else "-", len(rs) - len(ttg)))
    if a.json:
        with open(a.json, "w") as fo:
            json.dump(results, fo, indent=1)


if __name__ == "__main__":
    main()
