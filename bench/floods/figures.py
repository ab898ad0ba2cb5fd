#!/usr/bin/env python3
"""The victim's error under a flood of its command topic (docs/security.md, "Floods"): the shipped
realtime split wrist crossing (deploy/wrist-crossing-realtime-split.xml, FIFO 80, its budgets)
alone and beside each flood, --runs times each, alternating, every run from the command to its
exit.

  figures.py BUILD_BIN DEPLOY_DIR [--runs N] [--rates 1000,10000] [--domain D]

Floods: a plain Fast DDS writer (build/bin/intruder flood, the shipped rt_command profile:
data-sharing on this host) and a Cyclone DDS writer (build/bin/cyclone_peer flood, UDP) at each
rate, and a second deployment on the same domain (deploy/wrist-crossing-realtime.xml, its
controller writing `torque` at 1 kHz). Per kind: the victim's max position error (median and
worst of the runs, and the worst over the median of the runs alone), its exit statuses, the
foreign commands its plant refused (median), and the steps without a fresh command (median).
Run it inside /work/isolate.sh (or any private network namespace).
"""
import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

ap = argparse.ArgumentParser()
ap.add_argument("bin")
ap.add_argument("deploy")
ap.add_argument("--runs", type=int, default=3)
ap.add_argument("--rates", default="1000,10000")
ap.add_argument("--domain", type=int, default=57)
a = ap.parse_args()
a.bin, a.deploy = os.path.abspath(a.bin), os.path.abspath(a.deploy)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "support"))
from run_checks import copy_of, counter  # noqa: E402

exe = os.path.join(a.bin, "singularis")
profiles = os.path.join(a.deploy, "profiles", "singularis-qos.xml")
domain = str(a.domain)


def run_victim(split, tmp, tag, flood_cmd):
    f = None
    if flood_cmd:
        f = subprocess.Popen(flood_cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                             start_new_session=True)
        if "deploy" in flood_cmd:
            time.sleep(0.5)
        else:
            f.stdout.readline()
    metrics = os.path.join(tmp, tag + ".json")
    if os.path.exists(metrics):
        os.remove(metrics)
    t0 = time.monotonic()
    r = subprocess.run([exe, "deploy", split, "--domain", domain, "--metrics", metrics], capture_output=True,
                       text=True, timeout=180)
    wall = time.monotonic() - t0
    if f is not None:
        if f.poll() is None:
            os.killpg(f.pid, signal.SIGTERM)
        try:
            f.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(f.pid, signal.SIGKILL)
            f.communicate()
    m = json.load(open(metrics)) if os.path.exists(metrics) else {}
    return {"rc": r.returncode, "err_mm": m.get("max_position_error_mm"), "foreign": counter(r.stderr, "foreign_commands"),
            "missing": counter(r.stderr, "commands_missing"), "steps": counter(r.stderr, "steps"), "wall": wall}


with tempfile.TemporaryDirectory() as tmp:
    split = copy_of(os.path.join(a.deploy, "wrist-crossing-realtime-split.xml"), a.deploy, tmp)
    other = copy_of(os.path.join(a.deploy, "wrist-crossing-realtime.xml"), a.deploy, tmp, budgets=False)
    kinds = [("alone", None)]
    for rate in a.rates.split(","):
        kinds.append(("Fast DDS writer %s Hz" % rate,
                      [os.path.join(a.bin, "intruder"), "flood", domain, profiles, "rt_command", rate, "flooder"]))
        kinds.append(("Cyclone DDS writer %s Hz" % rate, [os.path.join(a.bin, "cyclone_peer"), "flood", domain, rate]))
    kinds.append(("second deployment", [exe, "deploy", other, "--domain", domain, "--quiet"]))
    results = {k: [] for k, _ in kinds}
    for i in range(a.runs):
        for k, cmd in kinds:
            results[k].append(run_victim(split, tmp, "run", cmd))
            print("run %d %s: %s" % (i + 1, k, results[k][-1]), file=sys.stderr, flush=True)
    alone = statistics.median([r["err_mm"] for r in results["alone"] if r["err_mm"] is not None])
    print("| flood | runs | exit statuses | max error mm, median (worst) | worst / alone median | foreign commands "
          "refused, median | steps without a fresh command, median |")
    print("|---|---|---|---|---|---|---|")
    for k, _ in kinds:
        rs = results[k]
        errs = [r["err_mm"] for r in rs if r["err_mm"] is not None]
        med = lambda xs: statistics.median(xs) if xs else float("nan")  # noqa: E731
        print("| %s | %d | %s | %.3f (%.3f) | %.3f | %s | %s |" % (
            k, len(rs), ",".join(str(r["rc"]) for r in rs), med(errs), max(errs) if errs else float("nan"),
            (max(errs) / alone) if errs else float("nan"), med([r["foreign"] or 0 for r in rs]),
            med([r["missing"] or 0 for r in rs])))
