#!/usr/bin/env python3
"""A foreign writer cannot displace the deployment's command (components/framework/README.md, "Who
may write"): the shipped realtime split wrist crossing (deploy/wrist-crossing-realtime-split.xml,
FIFO 80, its budgets) runs alone, then beside a flood on its command topic `torque`:

  test_floods.py EXE INTRUDER CYCLONE_PEER DEPLOY_DIR DOMAIN [RATE_HZ]

  * a plain Fast DDS writer (intruder flood, the shipped rt_command profile: data-sharing on this
    host) at RATE_HZ (default 10 kHz);
  * a Cyclone DDS writer (cyclone_peer flood, UDP) at RATE_HZ;
  * a second deployment on the same domain (deploy/wrist-crossing-realtime.xml, whose controller
    writes `torque` at 1 kHz and whose plant writes the victim's state topics).

Each flood runs from before the victim starts to after it ended. For each: the victim exits 0 (it
stopped cleanly, with its report; its copy has no budgets and a 0.5 s lease, see below), its plant
counted foreign commands (the flood reached it and was refused), no safety trip, and its max
position error (the metrics JSON) stays under 50 mm: the flood did not take the arm. The flood's
command is 40 N m on every joint, twice the wrist's limits (24.2, 20.1, 21.3 N m): applied in a
fraction of the cycles it would overpower the controller on the wrist and carry the arm away from
its path by far more. The error against the run alone is printed, not asserted: on a 2-vCPU VM the
flooder's own CPU load stalls even the victim's FIFO threads by up to ~100 ms (docs/realtime.md),
which measured 8.8 mm against 0.88 mm alone on a quiet machine and 14.7 mm against 7.0 mm under a
loaded CI run, so the ratio measures the machine; bench/floods/figures.py measures it over runs
(medians and worst).
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of, counter  # noqa: E402

exe, intruder, cyclone, deploy_dir, domain = sys.argv[1], sys.argv[2], sys.argv[3], os.path.abspath(sys.argv[4]), sys.argv[5]
rate = sys.argv[6] if len(sys.argv) > 6 else "10000"
cli = CliCheck(exe, "deploy", "deploy.floods")
check = cli.check
profiles = os.path.join(deploy_dir, "profiles", "singularis-qos.xml")
children = []


def start(cmd):
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    children.append(p)
    return p


def stop(p, timeout=30):
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGTERM)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
    return out, err


def ready(p, what):
    line = p.stdout.readline()
    check(line.strip() == "ready", "%s did not start: %r %r" % (what, line, p.poll()))


def victim(tmp, tag):
    metrics = os.path.join(tmp, tag + ".json")
    p = start([exe, "deploy", split, "--domain", domain, "--metrics", metrics])
    try:
        out, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGINT)
        out, err = p.communicate(timeout=60)
        err += "\n(victim did not end within 120 s)"
    m = json.load(open(metrics)) if os.path.exists(metrics) else {}
    return p.returncode, err, m


try:
    with tempfile.TemporaryDirectory() as tmp:
        # As shipped (FIFO 80, memory locked) but without its budgets and with a 0.5 s lease, for
        # the run alone and every flood alike: on a 2-vCPU VM whose busy CPUs stall even FIFO
        # threads for ~100 ms (docs/realtime.md), the 50 ms lease and the hold budget measure the
        # machine under the flood's own CPU load, not the command reader. The subject here is the
        # reader: the error against the run alone, the refused samples, the clean stop.
        split = copy_of(os.path.join(deploy_dir, "wrist-crossing-realtime-split.xml"), deploy_dir, tmp, budgets=False,
                        lease="0.5")
        other = copy_of(os.path.join(deploy_dir, "wrist-crossing-realtime.xml"), deploy_dir, tmp, budgets=False)
        rc, err, alone = victim(tmp, "alone")
        check(rc == 0, "alone: exit %d: %s" % (rc, err[-2000:]))
        base = alone.get("max_position_error_mm")
        figures = ["alone: max error %s mm" % base]
        floods = [("Fast DDS writer at %s Hz" % rate, [intruder, "flood", domain, profiles, "rt_command", rate, "flooder"]),
                  ("Cyclone DDS writer at %s Hz" % rate, [cyclone, "flood", domain, rate]),
                  ("a second deployment", [exe, "deploy", other, "--domain", domain, "--quiet"])]
        for what, cmd in floods:
            f = start(cmd)
            if "deploy" not in cmd:
                ready(f, what)
            else:
                time.sleep(0.5)
            rc, err, m = victim(tmp, what.split()[0])
            fout, ferr = stop(f)
            foreign = counter(err, "foreign_commands")
            err_mm = m.get("max_position_error_mm")
            figures.append("%s: max error %s mm, foreign commands %s, exit %d%s" %
                           (what, err_mm, foreign, rc, ("; " + fout.strip().splitlines()[-1]) if fout.strip() else ""))
            check(rc == 0, "%s: the victim's exit %d: %s" % (what, rc, err[-2500:]))
            check(foreign is not None and foreign > 0, "%s: no foreign command counted (%r): %s" % (what, foreign, err[-1500:]))
            trips = counter(err, "safety_trips")
            check(trips == 0, "%s: the victim's plant tripped its safety (%r): %s" % (what, trips, err[-1500:]))
            check(base is not None and err_mm is not None and err_mm < 50.0,
                  "%s: max error %r mm (alone %r mm): the flood carried the arm away (limit 50 mm)" % (what, err_mm, base))
        print("deploy.floods: " + "; ".join(figures))
finally:
    for p in children:
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
cli.finish()
