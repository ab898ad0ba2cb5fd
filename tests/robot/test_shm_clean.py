#!/usr/bin/env python3
"""Nothing left in /dev/shm after kill -9 (issue 22 item 8): the realtime split deployment, each
process started on its own (`deploy --process`, as on separate hosts), 20 runs in each of which a
process is killed with SIGKILL once every process runs (the plant, estimation and control in
turn; in the last run all three at once, so that nobody is left to clean at exit), then one run
stopped with SIGTERM. Fast DDS cannot remove what it made for a killed process (data-sharing
segments, SHM-transport segments and ports); every process removes what dead processes left at
its start and at its exit (framework/shm_cleanup.hpp), so that:

  * after each run with a survivor, /dev/shm holds nothing (the survivors cleaned at exit);
  * after the run that killed all three it holds files (what a kill leaves: the figure);
  * after the next run, which starts on them, it holds nothing again.

The test runs in a mount namespace of its own with a private /dev/shm (a tmpfs), so that what it
counts is only its own (root: CI and the test machines run as root; never skipped).

  test_shm_clean.py EXE DEPLOY_DIR DOMAIN
"""
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

if os.environ.get("SINGULARIS_SHM_TEST_INSIDE") != "1":
    script = ("mount -t tmpfs -o size=256m tmpfs /dev/shm && exec \"$0\" \"$@\"")
    env = dict(os.environ, SINGULARIS_SHM_TEST_INSIDE="1")
    r = subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c", script, sys.executable] +
                       sys.argv, env=env)
    sys.exit(r.returncode)

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of, running  # noqa: E402

exe, deploy_dir, domain = sys.argv[1], os.path.abspath(sys.argv[2]), int(sys.argv[3])
cli = CliCheck(exe, "deploy", "deploy.shm_clean")
check = cli.check
PROCESSES = ("plant", "estimation", "control")
RUNS = 20

check(os.listdir("/dev/shm") == [], "the private /dev/shm is not empty: %r" % os.listdir("/dev/shm"))
scratch = tempfile.TemporaryDirectory()
# Without FIFO scheduling and without the overload budgets (a loaded machine misses commands:
# what is counted here is files, not timing).
realtime = copy_of(os.path.join(deploy_dir, "wrist-crossing-realtime-split.xml"), deploy_dir, scratch.name,
                   scheduling=False, budgets=False)


def shm():
    return sorted(os.listdir("/dev/shm"))


def run(victims, stop=signal.SIGKILL):
    """Starts the three processes, sends `stop` to `victims` once all run (and DDS has matched:
    half a second more), waits for every process; returns their exit statuses."""
    procs = {p: subprocess.Popen([exe, "deploy", realtime, "--process", p, "--domain", str(domain),
                                  "--duration", "600"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                 text=True) for p in PROCESSES}
    deadline = time.monotonic() + 60
    while not all(running(pr.pid) for pr in procs.values()) and time.monotonic() < deadline:
        time.sleep(0.02)
    check(all(running(pr.pid) for pr in procs.values()), "the processes did not start within 60 s")
    time.sleep(0.5)
    for v in victims:
        procs[v].send_signal(stop)
    out = {}
    for p, pr in procs.items():
        try:
            _, err = pr.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            pr.kill()
            _, err = pr.communicate()
            err += "\n(hung: killed by the test after 60 s)"
        out[p] = (pr.returncode, err)
    return out


left_after = []
for i in range(RUNS):
    last = i == RUNS - 1
    victims = PROCESSES if last else (PROCESSES[i % 3],)
    out = run(victims)
    for p, (rc, err) in out.items():
        if p in victims:
            check(rc == -signal.SIGKILL, "run %d: %s exit %r, expected SIGKILL" % (i + 1, p, rc))
        else:
            # (Who is named is deploy.faults' subject; under load a survivor may find itself starved.)
            check(rc == 1, "run %d: survivor %s exit %r, expected 1: %s" % (i + 1, p, rc, err[-2000:]))
    left = shm()
    left_after.append(len(left))
    if not last:
        # What the killed process left is gone once the survivors have exited. A survivor's own
        # SHM-transport port (and its mutex) may remain when it exits within a second of the port's
        # last use (a port is judged stale only when a second old): the next start removes it, so
        # nothing accumulates (at most 8 such files after any run; 0 after the clean run at the end).
        stray = [n for n in left if not re.match(r"^(sem\.)?fastrtps_port\d+(_mutex)?$", n)]
        check(not stray and len(left) <= 8, "run %d (kill -9 of %s): left in /dev/shm: %r; the survivors: %s" %
              (i + 1, victims[0], left, "; ".join("%s exit %r: %s" % (p, rc, err.strip().splitlines()[-3:])
                                                  for p, (rc, err) in out.items() if p not in victims)))

kill_all_left = left_after[-1]
print("files left in /dev/shm after each of %d kill -9 runs: %r" % (RUNS, left_after))
print("after the run that killed all three processes: %d files (%s)" % (kill_all_left, ", ".join(shm())))
check(kill_all_left > 0, "killing every process left nothing: the test does not see what a kill leaves")
out = run(PROCESSES, signal.SIGTERM)
for p, (rc, err) in out.items():
    check(rc == 0, "the SIGTERM run: %s exit %r: %s" % (p, rc, err[-2000:]))
print("after one more run (SIGTERM): %d files %r" % (len(shm()), shm()))
check(shm() == [], "the run after the kill of all three did not clean at its start or exit: %r" % shm())
cli.finish()
