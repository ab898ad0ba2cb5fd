#!/usr/bin/env python3
"""Time from a fault to its detection and to the survivors' stop, per mode (issue 13's figure).

  bench/faults/detection.py build/bin/singularis deploy [--trials 10] [--domain 40] [--modes M,...]

Modes (realtime split, deploy/wrist-crossing-realtime-split.xml; by default under the normal
scheduler with the framework's default lease, 0.25 s; --scheduled: as shipped, FIFO 80 and 50 ms):
  process-kill      each process started with --process; kill -9 of control
  process-stop      the same; SIGSTOP of estimation (continued after the run)
  supervised-kill   `deploy FILE` (the supervisor); kill -9 of the control child
  netns-linkdown    one network namespace per process (UDP only, tests/support/netns.py); the
                    control host's link taken down (needs root)
Per trial: detection = the silence the first survivor reports ("not heard from for N ms": from
the peer's last heartbeat, which precedes the fault by at most lease/5, to the declaration);
stopped = from the fault to the last survivor's exit (or to deploy's exit, supervised);
held = the plant's timeout_hold_steps (ms it held the arm before its process stopped; it holds
command_timeout = 5 ms after the last command). Prints a markdown table: median and max.
"""
import argparse
import os
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "support"))
from run_checks import copy_of, counter, running  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("exe")
ap.add_argument("deploy_dir")
ap.add_argument("--trials", type=int, default=10)
ap.add_argument("--domain", type=int, default=40)
ap.add_argument("--modes", default="process-kill,process-stop,supervised-kill,netns-linkdown")
ap.add_argument("--scheduled", action="store_true",
                help="the shipped deployment as it is: FIFO 80 and a 50 ms lease (needs the privilege)")
a = ap.parse_args()
exe = os.path.abspath(a.exe)
deploy_dir = os.path.abspath(a.deploy_dir)
# Under the normal scheduler (and the framework's default lease, 0.25 s) unless --scheduled: the
# shipped deployment as it is, FIFO 80 and its 50 ms lease (docs/realtime.md).
scratch = tempfile.TemporaryDirectory()
f = copy_of(os.path.join(deploy_dir, "wrist-crossing-realtime-split.xml"), deploy_dir, scratch.name,
            scheduling=a.scheduled)
PROCESSES = ("plant", "estimation", "control")


def wait_running(pids):
    deadline = time.monotonic() + 30
    while not all(running(p) for p in pids):
        if time.monotonic() > deadline:
            raise RuntimeError("the processes did not start within 30 s")
        time.sleep(0.01)
    time.sleep(0.5)


def silence(err):
    m = re.search(r"was not heard from for (\d+) ms", err)
    return int(m.group(1)) if m else None


def held(err):
    return counter(err, "timeout_hold_steps")


def separate(domain, victim, sig, wrap=None, fault=None):
    procs = {}
    for p in PROCESSES:
        argv = [exe, "deploy", f, "--process", p, "--domain", str(domain)]
        procs[p] = subprocess.Popen(wrap(p, argv) if wrap else argv, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, text=True)
    try:
        wait_running([pr.pid for pr in procs.values()])
        t0 = time.monotonic()
        if fault:
            fault()
        else:
            procs[victim].send_signal(sig)
        ends, errs = [], {}
        for p, pr in procs.items():
            if p == victim and sig == signal.SIGSTOP:
                continue
            _, errs[p] = pr.communicate(timeout=60)
            ends.append(time.monotonic() - t0)
    finally:  # a failed trial leaves nothing running (the next one would compete with it)
        for pr in procs.values():
            if pr.poll() is None:
                pr.kill()
                pr.communicate()
    survivors = [p for p in PROCESSES if p != victim]
    detections = [s for s in (silence(errs[p]) for p in survivors) if s is not None]
    return (min(detections) if detections else None, max(ends) * 1000.0, held(errs.get("plant", "")))


def supervised(domain):
    sup = subprocess.Popen([exe, "deploy", f, "--domain", str(domain)], stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE, text=True)
    try:
        return kill_child(sup, domain)
    finally:
        if sup.poll() is None:  # a failed trial: the supervisor and its children go
            sup.kill()
            sup.communicate()
            subprocess.run(["pkill", "-9", "-f", "deploy %s --process .* --domain %d" % (f, domain)])


def kill_child(sup, domain):
    victim = None
    deadline = time.monotonic() + 30
    while victim is None:
        if time.monotonic() > deadline:
            raise RuntimeError("the control child was not found")
        r = subprocess.run(["pgrep", "-f", "deploy %s --process control --domain %d" % (f, domain)],
                           capture_output=True, text=True)
        pids = [int(x) for x in r.stdout.split()]
        victim = pids[0] if pids and running(pids[0]) else None
        time.sleep(0.01)
    time.sleep(0.5)
    t0 = time.monotonic()
    os.kill(victim, signal.SIGKILL)
    _, err = sup.communicate(timeout=60)
    return (silence(err), (time.monotonic() - t0) * 1000.0, held(err))


def remove_new_shm(before):
    """The trial's processes are all gone: the shared-memory files that appeared during it are
    theirs (a killed process leaves its data-sharing segments and ports), and the next trial on
    the same domain must not find them (a Fast DDS listener at FIFO 80 spun on such leftovers)."""
    for name in set(os.listdir("/dev/shm")) - before:
        if name.startswith(("fast_datasharing_", "fastrtps_", "sem.fastrtps_")):
            try:
                os.unlink(os.path.join("/dev/shm", name))
            except OSError:
                pass


rows = []
domain = a.domain
for mode in a.modes.split(","):
    results = []
    hosts = None
    if mode == "netns-linkdown":
        from netns import Hosts
        hosts = Hosts("sgb%d" % os.getpid(), PROCESSES)
    for i in range(a.trials):
        domain = a.domain + (domain - a.domain + 1) % 20
        before = set(os.listdir("/dev/shm"))
        try:
            if mode == "process-kill":
                results.append(separate(domain, "control", signal.SIGKILL))
            elif mode == "process-stop":
                results.append(separate(domain, "estimation", signal.SIGSTOP))
            elif mode == "supervised-kill":
                results.append(supervised(domain))
            elif mode == "netns-linkdown":
                hosts.link("control", up=True)
                results.append(separate(domain, "control", None, wrap=hosts.command,
                                        fault=lambda: hosts.link("control", up=False)))
        except (RuntimeError, subprocess.TimeoutExpired) as e:
            print("%s trial %d: %s" % (mode, i, e), file=sys.stderr)
        remove_new_shm(before)
    if hosts:
        hosts.teardown()

    def stat(k):
        v = [r[k] for r in results if r[k] is not None]
        return ("%.0f" % statistics.median(v), "%.0f" % max(v)) if v else ("-", "-")
    rows.append((mode, len(results)) + stat(0) + stat(1) + stat(2))

print("| mode | trials | detection p50 (ms) | max | fault to stopped p50 (ms) | max | plant held p50 (ms) | max |")
print("|---|---|---|---|---|---|---|---|")
for r in rows:
    print("| %s | %d | %s | %s | %s | %s | %s | %s |" % r)
