#!/usr/bin/env python3
"""Starts that failed, of N, per shipped realtime deployment (issue 22, item 10).

  bench/deploy/start_flakes.py build/bin/singularis [--starts 50] [--parallel 3] [--duration 2]
                               [--deployments wrist-crossing-realtime-split.xml,...] [--domain 166]

Each start is `singularis deploy deploy/FILE --duration D` (supervised, as shipped: FIFO 80,
memory locked, the 0.05 s lease of the split deployments) in a fresh network and mount namespace
of its own (its own loopback and /dev/shm: the starts never see each other over DDS), PARALLEL
of them at once, so that each one's start (configuring, creating the DDS entities, locking and
touching memory) overlaps the others' first cycles on the same CPUs, as in the issue's probe
(3 starts at once in fresh namespaces: 3 of 3 failed). A start failed if `deploy` did not exit 0
(exit 3, over a budget, counts too; the reason is printed), or if the plant ran no step. Prints one
line per failed start and a table: deployment, starts, failed, exit statuses, plant steps (median,
min). Needs root (unshare). Not a test: nothing is asserted.
"""
import argparse
import collections
import os
import re
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT = ["wrist-crossing-realtime.xml", "wrist-crossing-realtime-split.xml", "controller-swap.xml"]
NAMESPACE = """ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo 2>/dev/null
mount -t tmpfs tmpfs /dev/shm; exec "$@" """

ap = argparse.ArgumentParser()
ap.add_argument("exe")
ap.add_argument("--starts", type=int, default=50)
ap.add_argument("--parallel", type=int, default=3)
ap.add_argument("--duration", type=float, default=2.0)
ap.add_argument("--deployments", default=",".join(DEFAULT))
ap.add_argument("--domain", type=int, default=166)
ap.add_argument("--keep", help="a directory: the stderr of every failed start is written there")
a = ap.parse_args()
exe = os.path.abspath(a.exe)


def start(path):
    cmd = ["unshare", "--net", "--mount", "--propagation", "private", "bash", "-c", NAMESPACE, "bash",
           exe, "deploy", path, "--domain", str(a.domain), "--duration", str(a.duration)]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def outcome(p):
    try:
        _, err = p.communicate(timeout=120 + 5 * a.duration)
    except subprocess.TimeoutExpired:
        p.kill()
        _, err = p.communicate()
        return -9, 0, "hung: killed after %d s" % (120 + 5 * a.duration), err
    m = re.search(r"^\s*plant:.*?\bsteps (\d+)", err, re.M)
    steps = int(m.group(1)) if m else 0
    heads = [l for l in err.splitlines() if l.startswith("singularis deploy:") and ("failed" in l or "warning" in l)]
    why = heads[0] if heads else (err.strip().splitlines() or ["(no output)"])[-1]
    return p.returncode, steps, why, err


rows = []
for name in a.deployments.split(","):
    path = os.path.join(ROOT, "deploy", name)
    results = []
    t0 = time.monotonic()
    while len(results) < a.starts:
        batch = [start(path) for _ in range(min(a.parallel, a.starts - len(results)))]
        for p in batch:
            rc, steps, why, err = outcome(p)
            results.append((rc, steps))
            if rc != 0 or steps == 0:
                if a.keep:
                    os.makedirs(a.keep, exist_ok=True)
                    with open(os.path.join(a.keep, "%s.%d.err" % (name, len(results))), "w") as f:
                        f.write(err)
                print("%s start %d: exit %d, plant steps %d: %s" % (name, len(results), rc, steps, why[:300]),
                      flush=True)
    failed = sum(1 for rc, steps in results if rc != 0 or steps == 0)
    exits = collections.Counter(rc for rc, _ in results)
    steps = [s for _, s in results]
    rows.append((name, len(results), failed, dict(sorted(exits.items())), statistics.median(steps), min(steps),
                 time.monotonic() - t0))
    print("%s: %d of %d starts failed" % (name, failed, len(results)), flush=True)

print("\n| deployment | starts (%d at once) | failed | exit statuses | plant steps median | min |" % a.parallel)
print("|---|---|---|---|---|---|")
for name, n, failed, exits, med, lo, _ in rows:
    print("| %s | %d | **%d** | %s | %d | %d |" % (name, n, failed, " ".join("%d: %d" % kv for kv in exits.items()),
                                                    med, lo))
