#!/usr/bin/env python3
"""Faults in a running split deployment, each process started on its own (`deploy --process`, as
on separate hosts) or under the supervisor (`deploy FILE`): real processes, real signals.

  test_faults.py EXE DEPLOY_DIR DOMAIN

  * realtime, kill -9 of the control process: the plant and estimation exit 1 naming 'control',
    having not heard from it for at least the lease (0.25 s); the plant held the arm
    (timeout_hold_steps > 0 in its report);
  * realtime, SIGSTOP of estimation for 1.5 s (longer than the lease): the plant and control exit
    1 naming 'estimation'; estimation, continued, exits 1 saying that it was not running, and
    blames no healthy peer;
  * lockstep with a 3 s lease, SIGSTOP of estimation for 0.5 s (shorter than the lease): the stall
    is survived, every process exits 0, and the metrics equal `singularis sim`'s (to 1e-9);
  * supervised realtime, SIGSTOP of estimation: `deploy` exits 1 and its first failure is
    "process 'estimation' failed" (whichever process found it).

Timings are not asserted (they are figures, see bench/faults): only what is detected, who is
named and what each process does; a generous limit (60 s) catches a hang.
"""
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import absolutise, close, counter, reason, running, unscheduled  # noqa: E402

exe, deploy_dir, base_domain = sys.argv[1], os.path.abspath(sys.argv[2]), int(sys.argv[3])
cli = CliCheck(exe, "deploy", "deploy.faults")
check = cli.check
PROCESSES = ("plant", "estimation", "control")


def wait_running(pids, what):
    deadline = time.monotonic() + 30
    while not all(running(p) for p in pids):
        if time.monotonic() > deadline:
            check(False, "%s: the processes did not start within 30 s" % what)
            return False
        time.sleep(0.02)
    return True


def start_processes(f, domain, extra=None):
    procs = {}
    for p in PROCESSES:
        args = [exe, "deploy", f, "--process", p, "--domain", str(domain)] + (extra or {}).get(p, [])
        procs[p] = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return procs


def finish(procs):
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


def silence_ms(err, peer):
    """The silence that a survivor reports for `peer` ('not heard from for N ms'), or None."""
    m = re.search(r"process '%s' was not heard from for (\d+) ms" % peer, err)
    return int(m.group(1)) if m else None


scratch = tempfile.TemporaryDirectory()
realtime = unscheduled(os.path.join(deploy_dir, "wrist-crossing-realtime-split.xml"), deploy_dir, scratch.name)

# ---- kill -9 of the control process, realtime ----
procs = start_processes(realtime, base_domain)
if wait_running([p.pid for p in procs.values()], "kill"):
    time.sleep(0.5)
    procs["control"].send_signal(signal.SIGKILL)
res = finish(procs)
check(res["control"][0] == -signal.SIGKILL, "kill: control exit %r" % (res["control"][0],))
for p in ("plant", "estimation"):
    rc, err = res[p]
    check(rc == 1, "kill: %s exit %r, expected 1: %s" % (p, rc, err))
    check("process 'control'" in reason(err, p), "kill: %s does not name 'control': %s" % (p, err))
    s = silence_ms(err, "control")
    check(s is None or s >= 250, "kill: %s reports a silence of %r ms, below the 250 ms lease" % (p, s))
held = counter(res["plant"][1], "timeout_hold_steps")
check(held is not None and held > 0, "kill: the plant did not hold the arm (timeout_hold_steps %r)" % (held,))

# ---- SIGSTOP of estimation for longer than the lease, realtime ----
procs = start_processes(realtime, base_domain + 1)
if wait_running([p.pid for p in procs.values()], "stop"):
    time.sleep(0.5)
    procs["estimation"].send_signal(signal.SIGSTOP)
    time.sleep(1.5)
    procs["estimation"].send_signal(signal.SIGCONT)
res = finish(procs)
for p in ("plant", "control"):
    rc, err = res[p]
    check(rc == 1, "stop: %s exit %r, expected 1: %s" % (p, rc, err))
    check("process 'estimation'" in reason(err, p), "stop: %s does not name 'estimation': %s" % (p, err))
rc, err = res["estimation"]
check(rc == 1, "stop: estimation exit %r, expected 1: %s" % (rc, err))
check("process 'estimation' was not running for" in err, "stop: estimation does not say it was stopped: %s" % err)
for peer in ("plant", "control"):
    check("process '%s' was not heard from" % peer not in err, "stop: estimation blames '%s': %s" % (peer, err))

# ---- SIGSTOP shorter than the lease, lockstep: survived, results unchanged ----
with tempfile.TemporaryDirectory() as tmp:
    with open(os.path.join(deploy_dir, "wrist-crossing-split.xml")) as f:
        text = f.read()
    anchor = "  <budget " if "  <budget " in text else "  <process "  # the schema's order
    text = text.replace(anchor, '  <liveliness lease="3"/>\n' + anchor, 1)
    text = absolutise(text, deploy_dir)
    lockstep = os.path.join(tmp, "lease3.xml")
    with open(lockstep, "w") as f:
        f.write(text)
    sim_json, dep_json = os.path.join(tmp, "sim.json"), os.path.join(tmp, "deploy.json")
    r = subprocess.run([exe, "sim", "--scenario", "wrist-crossing", "--controller", "paper", "--json", sim_json],
                       capture_output=True, text=True)
    check(r.returncode == 0, "short stop: sim failed: %s" % r.stderr)
    procs = start_processes(lockstep, base_domain + 2, {"control": ["--metrics", dep_json]})
    if wait_running([p.pid for p in procs.values()], "short stop"):
        time.sleep(0.3)
        procs["estimation"].send_signal(signal.SIGSTOP)
        time.sleep(0.5)
        procs["estimation"].send_signal(signal.SIGCONT)
    res = finish(procs)
    for p in PROCESSES:
        check(res[p][0] == 0, "short stop: %s exit %r, expected 0: %s" % (p, res[p][0], res[p][1]))
    if os.path.exists(dep_json) and os.path.exists(sim_json):
        with open(sim_json) as a, open(dep_json) as b:
            sim, dep = json.load(a), json.load(b)
        sim = sim[0] if isinstance(sim, list) else sim
        # The deployment's metrics add the plant's switch figures (see test_deploy_cli.py).
        diffs = close({k: dep.get(k) for k in sim}, sim)
        check(not diffs, "short stop: metrics differ from sim's: %s" % "; ".join(diffs[:5]))
        check(dep.get("cycles_without_command") == 0 and dep.get("cycles_with_two_commands") == 0,
              "short stop: command figures %r, %r" % (dep.get("cycles_without_command"),
                                                      dep.get("cycles_with_two_commands")))
    else:
        check(False, "short stop: no metrics (%s)" % res["control"][1])

# ---- supervised, SIGSTOP of a child ----
sup = subprocess.Popen([exe, "deploy", realtime, "--domain", str(base_domain + 3)], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
victim = None
deadline = time.monotonic() + 30
while victim is None and time.monotonic() < deadline and sup.poll() is None:
    r = subprocess.run(["pgrep", "-f", "deploy %s --process estimation --domain %d" % (realtime, base_domain + 3)],
                       capture_output=True, text=True)
    pids = [int(x) for x in r.stdout.split()]
    victim = pids[0] if pids and running(pids[0]) else None
    time.sleep(0.05)
check(victim is not None, "supervised: the estimation child was not found running")
if victim is not None:
    time.sleep(0.5)
    os.kill(victim, signal.SIGSTOP)
try:
    _, err = sup.communicate(timeout=60)
except subprocess.TimeoutExpired:
    sup.kill()
    _, err = sup.communicate()
check(sup.returncode == 1, "supervised: deploy exit %r, expected 1: %s" % (sup.returncode, err))
# The supervisor's headlines ("singularis deploy: process 'P' failed ..."). The stopped child's
# own last words may come first when the supervisor's SIGTERM wakes it ("singularis deploy:
# process 'estimation': Fast DDS threw from one of its threads: ...", seen in a fresh-clone run);
# they name it too, and are not a headline.
fails = [l for l in err.splitlines() if re.match(r"singularis deploy: process '[^']+' failed", l)]
# The headline names the process that failed, not the one that reported it first.
check(bool(fails) and fails[0].startswith("singularis deploy: process 'estimation' failed"),
      "supervised: the first failure does not name 'estimation' as the process that failed: %s" %
      "\n".join(fails or [err]))

scratch.cleanup()
cli.finish()
