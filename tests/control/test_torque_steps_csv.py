#!/usr/bin/env python3
"""The torque-step metrics of `singularis sim` (torque_steps in the JSON) recomputed by brute force
from the run's CSV (tau1..n, in_<region>, replanned), written here from the definition in
docs/method.md ("Torque steps and the noise floor"), not from the C++ code:

  step k (k >= 1): |tau_k - tau_{k-1}|_inf, its joint the first with the largest |difference|;
  an event at cycle k0 (a region's in_ flag changes at k0, or replanned = 1 at k0) owns the steps
  k0 .. k0 + 9; where several do, the latest (at one cycle a region's over a re-plan);
  a step no event owns is inside the first region whose flag is 1 at k and k - 1, else outside;
  the floor: the nearest-rank p99 of the steps no event owns and neither of whose cycles saturated
  (|tau_j| above the effort limit of the robot's URDF, read here); clean: worst <= 3 x floor.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

exe = sys.argv[1]
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def effort_limits(scenario):
    """The effort limits of the scenario's robot, in joint order, from the URDF itself."""
    sc = ET.parse(os.path.join(ROOT, "deploy", "scenarios", scenario + ".xml")).getroot()
    robot = sc.find("robot")
    urdf = os.path.join(ROOT, "deploy", "scenarios", robot.get("urdf")) if robot is not None else \
        os.path.join(ROOT, "deploy", "robots", "puma560.urdf")
    return [float(j.find("limit").get("effort")) for j in ET.parse(urdf).getroot().findall("joint")
            if j.get("type") == "revolute"]
W = 10
failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)
        print("FAIL: " + msg)


def near(a, b, what):
    ok = (a is None and b is None) or (a is not None and b is not None and abs(a - b) <= 1e-6 * max(1.0, abs(b)))
    check(ok, "%s: %r (JSON) vs %r (CSV)" % (what, a, b))


def p99(values):
    if not values:
        return None
    v = sorted(values)
    return v[min(len(v) - 1, max(0, math.ceil(0.99 * len(v)) - 1))]


def recompute(rows, regions, limits):
    n = sum(1 for k in rows[0] if k.startswith("tau"))
    tau = [[float(r["tau%d" % (j + 1)]) for j in range(n)] for r in rows]
    sat = [any(abs(t[j]) > limits[j] for j in range(n)) for t in tau]
    inside = [[r["in_" + g] == "1" for g in regions] for r in rows]
    replanned = [r["replanned"] == "1" for r in rows]
    N = len(rows)
    events = []  # (k0, kind, region index), in the order that decides ties
    for k in range(1, N):
        if replanned[k]:
            events.append((k, "replan", None))
        for g in range(len(regions)):
            if inside[k][g] != inside[k - 1][g]:
                events.append((k, "entry" if inside[k][g] else "exit", g))
    owner = [None] * N
    for e in events:
        for k in range(e[0], min(N, e[0] + W)):
            owner[k] = e
    steps = []
    for k in range(1, N):
        d = [abs(tau[k][j] - tau[k - 1][j]) for j in range(n)]
        v = max(d)
        joint = d.index(v) + 1
        ins = next((g for g in range(len(regions)) if inside[k][g] and inside[k - 1][g]), None)
        steps.append({"k": k, "value": v, "joint": joint, "d": d, "owner": owner[k], "inside": ins,
                      "quiet": owner[k] is None and not sat[k] and not sat[k - 1]})
    quiet = [s["value"] for s in steps if s["quiet"]]
    quiet_in = [s["value"] for s in steps if s["quiet"] and s["inside"] is not None]
    quiet_out = [s["value"] for s in steps if s["quiet"] and s["inside"] is None]
    out = {"steps": steps, "floor": p99(quiet), "floor_inside": p99(quiet_in), "floor_outside": p99(quiet_out),
           "quiet": len(quiet), "n": n, "per_region": {}}
    for g, name in enumerate(regions):
        pr = {}
        pr["inside"] = [s for s in steps if s["owner"] is None and inside[s["k"]][g] and inside[s["k"] - 1][g]]
        pr["entry"] = [s for s in steps if any(e[1] == "entry" and e[2] == g and e[0] <= s["k"] < e[0] + W for e in events)]
        pr["exit"] = [s for s in steps if any(e[1] == "exit" and e[2] == g and e[0] <= s["k"] < e[0] + W for e in events)]
        out["per_region"][name] = pr
    out["saturated"] = sum(sat)
    return out, regions


def largest(steps, key=lambda s: s["value"]):
    return max(steps, key=key) if steps else None


def unique_top(steps, key=lambda s: s["value"]):
    v = sorted((key(s) for s in steps), reverse=True)
    return len(v) < 2 or v[0] - v[1] > 1e-6 * max(1.0, v[0])


def where_of(s, regions):
    if s["owner"] is not None:
        k0, kind, g = s["owner"]
        return kind, (regions[g] if g is not None else None), s["k"] - k0
    if s["inside"] is not None:
        return "inside", regions[s["inside"]], None
    return "outside", None, None


with tempfile.TemporaryDirectory() as tmp:
    for scenario, law in [("elbow-retraction", "paper"), ("wrist-crossing-sideways", "blend"),
                          ("boundary-graze", "paper"), ("ur5e-wrist-crossing", "reduced")]:
        c, j = os.path.join(tmp, "run.csv"), os.path.join(tmp, "run.json")
        r = subprocess.run([exe, "sim", "--scenario", scenario, "--controller", law, "--csv", c, "--json", j, "--overwrite"],
                           capture_output=True, text=True)
        check(r.returncode == 0, "%s/%s: sim failed: %s" % (scenario, law, r.stderr))
        if r.returncode != 0:
            continue
        m = json.load(open(j))
        ts = m["torque_steps"]
        rows = list(csv.DictReader(open(c)))
        regions = [k[3:] for k in rows[0] if k.startswith("in_")]
        ref, _ = recompute(rows, regions, effort_limits(scenario))
        check(ref["saturated"] == m["saturated_cycles"], "%s/%s: saturated cycles %d vs %d" % (scenario, law, ref["saturated"], m["saturated_cycles"]))
        tag = "%s/%s" % (scenario, law)
        steps = ref["steps"]
        # The run has what the test is about: events and steps inside regions.
        check(any(s["owner"] is not None for s in steps), tag + ": no event in the run")
        worst = largest(steps)
        near(ts["worst"]["value"], worst["value"], tag + " worst")
        near(m["max_torque_jump"], worst["value"], tag + " max_torque_jump")
        if unique_top(steps):
            where, region, after = where_of(worst, regions)
            check(abs(ts["worst"]["t"] - float(rows[worst["k"]]["t"])) < 1e-9, tag + " worst t")
            check(ts["worst"]["joint"] == worst["joint"], tag + " worst joint")
            check((ts["worst"]["where"], ts["worst"]["region"], ts["worst"]["cycles_after"]) == (where, region, after),
                  "%s worst place %r vs %r" % (tag, (ts["worst"]["where"], ts["worst"]["region"], ts["worst"]["cycles_after"]),
                                               (where, region, after)))
        for jn in range(ref["n"]):
            best = largest(steps, key=lambda s: s["d"][jn])
            near(ts["per_joint"][jn]["value"], best["d"][jn], "%s joint %d" % (tag, jn + 1))
        near(ts["floor"], ref["floor"], tag + " floor")
        near(m["torque_jump_noise_floor"], ref["floor"], tag + " torque_jump_noise_floor")
        near(ts["floor_inside"], ref["floor_inside"], tag + " floor_inside")
        near(ts["floor_outside"], ref["floor_outside"], tag + " floor_outside")
        check(ts["quiet_steps"] == ref["quiet"], "%s quiet steps %d vs %d" % (tag, ts["quiet_steps"], ref["quiet"]))
        if ref["floor"]:
            check(ts["clean"] == (worst["value"] <= 3.0 * ref["floor"]), tag + " clean")
        exits = []
        for name in regions:
            for kind in ("inside", "entry", "exit"):
                got = ts["regions"][name][kind]
                want = largest(ref["per_region"][name][kind])
                near(got["value"] if got else None, want["value"] if want else None, "%s %s %s" % (tag, name, kind))
            if ref["per_region"][name]["exit"]:
                exits.append(largest(ref["per_region"][name]["exit"])["value"])
        near(m["max_torque_jump_at_exit"], max(exits) if exits else None, tag + " max_torque_jump_at_exit")
        print("%s: worst %.3f N m (%s), floor %.3f, %d quiet steps: recomputed" %
              (tag, worst["value"], ts["worst"]["where"], ref["floor"] or 0, ref["quiet"]))

sys.exit(1 if failures else 0)
