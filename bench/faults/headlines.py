#!/usr/bin/env python3
"""Whether `singularis deploy`'s headline (its first "process 'X' failed" line) names the process
that failed (issue 22: 9 of 9 named the process that reported it instead).

  bench/faults/headlines.py build/bin/singularis deploy [--trials 1] [--domain 58]

For each process P of the realtime split wrist crossing (deploy/wrist-crossing-realtime-split.xml
under the normal scheduler, the framework's lease of 0.25 s: a copy without <scheduling>) and each
fault: SIGKILL of P, SIGSTOP of P for 1.5 s (longer than the lease), and P's component failing by
itself (the plant's safety monitor, tripped by a controller whose gains the deployment sets: only
for P = plant, where the failure is the plant's). The deployment is supervised (`deploy FILE`);
1.5 s after P's child runs, the fault. Prints one line per case (the headline) and the count of
headlines that name P. Run it inside /work/isolate.sh.
"""
import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "support"))
from run_checks import copy_of, running  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("exe")
ap.add_argument("deploy_dir")
ap.add_argument("--trials", type=int, default=1)
ap.add_argument("--domain", type=int, default=58)
a = ap.parse_args()
deploy_dir = os.path.abspath(a.deploy_dir)


def child_pid(path, process, domain):
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        r = subprocess.run(["pgrep", "-f", "deploy %s --process %s --domain %d" % (path, process, domain)],
                           capture_output=True, text=True)
        pids = [int(x) for x in r.stdout.split()]
        if pids and running(pids[0]):
            return pids[0]
        time.sleep(0.05)
    return None


def case(path, process, fault, domain, sets=()):
    extra = [x for s in sets for x in ("--set", s)]
    dep = subprocess.Popen([a.exe, "deploy", path, "--domain", str(domain), "--duration", "30", *extra],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    pid = child_pid(path, process, domain)
    if pid is not None and fault != "self":
        time.sleep(1.5)
        if fault == "kill":
            os.kill(pid, signal.SIGKILL)
        else:
            os.kill(pid, signal.SIGSTOP)
            time.sleep(1.5)
            try:
                os.kill(pid, signal.SIGCONT)
            except ProcessLookupError:
                pass
    try:
        _, err = dep.communicate(timeout=90)
    except subprocess.TimeoutExpired:
        dep.kill()
        _, err = dep.communicate()
    heads = [l for l in err.splitlines() if re.match(r"singularis deploy: process '[^']+' failed", l)]
    return dep.returncode, heads[0] if heads else "(no failure line)"


with tempfile.TemporaryDirectory() as tmp:
    path = copy_of(os.path.join(deploy_dir, "wrist-crossing-realtime-split.xml"), deploy_dir, tmp, scheduling=False,
                   budgets=False)
    right = total = 0
    d = a.domain
    for _ in range(a.trials):
        cases = [(p, f, ()) for p in ("plant", "estimation", "control") for f in ("kill", "stop")]
        # The plant fails by itself: its safety monitor stops a controller that saturates the arm.
        cases.append(("plant", "self", ("controller.kp_position=1e6", "controller.kv_position=0")))
        for p, f, sets in cases:
            rc, head = case(path, p, f, d, sets)
            ok = head.startswith("singularis deploy: process '%s' failed" % p)
            right += 1 if ok else 0
            total += 1
            print("%-10s %-5s exit %d %s: %s" % (p, f, rc, "names it" if ok else "WRONG", head[:220]), flush=True)
    print("headlines naming the process that failed: %d of %d" % (right, total))
