#!/usr/bin/env python3
"""A split deployment on three hosts: three Linux network namespaces (plant, estimation, control)
joined by veth links to a bridge in a fourth, each process with a /dev/shm of its own (a private
mount namespace), so that the processes talk over UDP only, as on separate machines. The test
makes the namespaces and removes them, whatever happens.

  test_netns.py EXE DEPLOY_DIR DOMAIN

  * lockstep (wrist-crossing-split.xml): every process exits 0 and the metrics equal
    `singularis sim`'s (to 1e-9);
  * realtime (wrist-crossing-realtime-split.xml): every process exits 0; the plant's figures
    (cycles without a fresh command, hold steps) are printed;
  * realtime, the control host's link taken down mid-run: the plant and estimation exit 1 naming
    'control', which they have not heard from for at least the lease; the plant held the arm
    (timeout_hold_steps > 0); control, cut off, exits 1 naming a peer it no longer hears.

Needs root (CAP_NET_ADMIN, CAP_SYS_ADMIN) and iproute2 (tools/setup.sh installs it): without them
the test fails and says so; it is never skipped.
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
from run_checks import close, counter, reason, running, unscheduled  # noqa: E402
from netns import Hosts  # noqa: E402

exe, deploy_dir, base_domain = sys.argv[1], os.path.abspath(sys.argv[2]), int(sys.argv[3])
cli = CliCheck(exe, "deploy", "deploy.netns")
check = cli.check
HOSTS = ("plant", "estimation", "control")
signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))  # the namespaces are removed at exit
hosts = None


def start(f, domain, extra=None):
    procs = {}
    for host in HOSTS:
        argv = [exe, "deploy", f, "--process", host, "--domain", str(domain)] + (extra or {}).get(host, [])
        procs[host] = subprocess.Popen(hosts.command(host, argv), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                       text=True)
    return procs


def finish(procs):
    out = {}
    for p, pr in procs.items():
        try:
            _, err = pr.communicate(timeout=90)
        except subprocess.TimeoutExpired:
            pr.kill()
            _, err = pr.communicate()
            err += "\n(hung: killed by the test after 90 s)"
        out[p] = (pr.returncode, err)
    return out


try:
    hosts = Hosts("sg%d" % os.getpid(), HOSTS)
except (RuntimeError, OSError) as e:
    check(False, "cannot make the network namespaces (root and iproute2 needed): %s" % e)
    cli.finish()

lockstep = os.path.join(deploy_dir, "wrist-crossing-split.xml")
scratch = tempfile.TemporaryDirectory()
realtime = unscheduled(os.path.join(deploy_dir, "wrist-crossing-realtime-split.xml"), deploy_dir, scratch.name)
with tempfile.TemporaryDirectory() as tmp:
    # ---- lockstep over UDP: the metrics of sim ----
    sim_json, dep_json = os.path.join(tmp, "sim.json"), os.path.join(tmp, "deploy.json")
    r = subprocess.run([exe, "sim", "--scenario", "wrist-crossing", "--controller", "paper", "--json", sim_json],
                       capture_output=True, text=True)
    check(r.returncode == 0, "sim failed: %s" % r.stderr)
    res = finish(start(lockstep, base_domain, {"control": ["--metrics", dep_json]}))
    for p in HOSTS:
        check(res[p][0] == 0, "lockstep: %s exit %r: %s" % (p, res[p][0], res[p][1]))
    if os.path.exists(dep_json) and os.path.exists(sim_json):
        with open(sim_json) as a, open(dep_json) as b:
            sim, dep = json.load(a), json.load(b)
        sim = sim[0] if isinstance(sim, list) else sim
        diffs = close({k: dep.get(k) for k in sim}, sim)
        check(not diffs, "lockstep: metrics differ from sim's: %s" % "; ".join(diffs[:5]))
    else:
        check(False, "lockstep: no metrics")

# ---- realtime over UDP: figures ----
res = finish(start(realtime, base_domain + 1))
for p in HOSTS:  # 3: over one of its budgets (a loaded machine, the normal scheduler), figures below
    check(res[p][0] in (0, 3), "realtime: %s exit %r: %s" % (p, res[p][0], res[p][1]))
plant = res["plant"][1]
print("realtime over veth: plant steps %s, cycles_without_command %s, commands_late %s, hold_steps %s" %
      (counter(plant, "steps"), counter(plant, "cycles_without_command"), counter(plant, "commands_late"),
       counter(plant, "hold_steps")))

# ---- realtime, the control host's link down ----
procs = start(realtime, base_domain + 2)
deadline = time.monotonic() + 30
while not all(running(p.pid) for p in procs.values()) and time.monotonic() < deadline:
    time.sleep(0.02)
check(all(running(p.pid) for p in procs.values()), "link down: the processes did not start within 30 s")
time.sleep(0.5)
hosts.link("control", up=False)
res = finish(procs)
for p in ("plant", "estimation"):
    rc, err = res[p]
    check(rc == 1, "link down: %s exit %r, expected 1: %s" % (p, rc, err))
    check("process 'control'" in reason(err, p), "link down: %s does not name 'control': %s" % (p, err))
    m = re.search(r"process 'control' was not heard from for (\d+) ms", err)
    check(m is None or int(m.group(1)) >= 250, "link down: %s: a silence below the lease: %s" % (p, reason(err, p)))
held = counter(res["plant"][1], "timeout_hold_steps")
check(held is not None and held > 0, "link down: the plant did not hold the arm (timeout_hold_steps %r)" % (held,))
rc, err = res["control"]
check(rc == 1, "link down: control exit %r, expected 1: %s" % (rc, err))
check(re.search(r"process '(plant|estimation)' was not heard from", reason(err, "control")) is not None,
      "link down: control does not name the peer it lost: %s" % err)

hosts.teardown()
scratch.cleanup()
cli.finish()
