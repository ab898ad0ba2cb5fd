#!/usr/bin/env python3
"""The realtime split deployment beside busy loops, with and without its <scheduling>.

  bench/deploy/load_figure.py build/bin/singularis [--runs 3] [--duration 60] [--busy 2]
                              [--domain 178] [--deployment deploy/wrist-crossing-realtime-split.xml]
                              [--json FILE]

Each run starts BUSY busy loops at normal priority (SCHED_OTHER, nice 0), runs `singularis deploy`
on the deployment for DURATION s (plant.duration set to it: past the scenario's 6.5 s the arm is
held at the goal by the controller), stops the loops and reads the plant's counters from the report:
commands_missing (steps without a fresh command), cycles_without_command (command cycles no
command ever arrived for), hold_steps, longest_hold_steps, and the exit status (3: over budget).
"with" is the shipped file (every process SCHED_FIFO 80, memory locked); "without" is the same file
with its <scheduling> elements removed (the budgets kept). The two alternate, so that both see the
same background. Prints the medians (and every run) as a markdown table; not a test: nothing is
asserted.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "support"))
from run_checks import absolutise  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
COUNTERS = ["steps", "commands_missing", "cycles_without_command", "hold_steps", "longest_hold_steps"]


def plant_counters(stderr):
    line = next((l for l in stderr.splitlines() if l.strip().startswith("plant:") and "commands_missing" in l), "")
    out = {}
    for name in COUNTERS:
        m = re.search(r"(?:^|[ ,:])%s (\S+?)(?:,|$)" % name, line)
        out[name] = float(m.group(1)) if m else float("nan")
    return out


def run_once(exe, path, duration, busy, domain):
    loops = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(busy)]
    try:
        # The scenario's own run is 6.5 s: the plant keeps stepping (the arm held at the goal) for DURATION.
        r = subprocess.run([exe, "deploy", path, "--domain", str(domain), "--duration", str(duration),
                            "--set", "plant.duration=%g" % duration],
                           capture_output=True, text=True, timeout=duration + 120)
    finally:
        for p in loops:
            p.kill()
            p.wait()
    c = plant_counters(r.stderr)
    c["exit"] = r.returncode
    c["over_budget"] = [l.split("budget of component 'plant': ")[-1] for l in r.stderr.splitlines()
                        if "over budget" in l]
    if any(v != v for v in c.values() if isinstance(v, float)):
        print(r.stderr[-2000:], file=sys.stderr)
    return c


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exe")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--busy", type=int, default=2)
    ap.add_argument("--domain", type=int, default=178)
    ap.add_argument("--deployment", default=os.path.join(ROOT, "deploy", "wrist-crossing-realtime-split.xml"))
    ap.add_argument("--json")
    a = ap.parse_args()
    deploy_dir = os.path.dirname(os.path.abspath(a.deployment))
    with open(a.deployment) as f:
        shipped = f.read()
    without = re.sub(r"\n\s*<scheduling [^>]*/>", "", shipped)
    results = {"with": [], "without": []}
    with tempfile.TemporaryDirectory() as tmp:
        paths = {}
        for name, text in (("with", shipped), ("without", without)):
            paths[name] = os.path.join(tmp, name + ".xml")
            with open(paths[name], "w") as f:
                f.write(absolutise(text, deploy_dir))
        for i in range(a.runs):
            for name in ("with", "without"):
                c = run_once(a.exe, paths[name], a.duration, a.busy, a.domain)
                results[name].append(c)
                print("run %d %-7s %s" % (i + 1, name, json.dumps(c)), flush=True)
    print("\n%s, %g s, %d busy loops, %d runs each (medians; every run in brackets)\n" %
          (os.path.basename(a.deployment), a.duration, a.busy, a.runs))
    print("| scheduling | " + " | ".join(COUNTERS) + " | exit |")
    print("|---" * (len(COUNTERS) + 2) + "|")
    for name in ("with", "without"):
        rs = results[name]
        cells = ["%g [%s]" % (statistics.median(r[k] for r in rs), " ".join("%g" % r[k] for r in rs)) for k in COUNTERS]
        print("| %s | %s | %s |" % (name, " | ".join(cells), " ".join(str(r["exit"]) for r in rs)))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
