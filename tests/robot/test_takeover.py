#!/usr/bin/env python3
"""Nobody takes the arm: the switch and load services of a plain deployment answer only its own
processes and the operators it declares (components/framework/README.md, "Who may operate"), and
the plant's safety monitor stops what a declared operator loads if it runs the arm away
(docs/plant.md). Real attackers: `intruder` (tests/robot/intruder.cpp), a plain Fast DDS program
with none of the framework's code, and `singularis switch` under another participant name.

  test_takeover.py EXE INTRUDER DEPLOY_DIR DOMAIN      (uses DOMAIN and DOMAIN + 1)

  * DOMAIN: the shipped realtime controller swap (deploy/controller-swap.xml, which declares
    <operator participant="singularis/operator" load="true"/>; without its overload budgets) runs.
    The intruder, participant 'intruder', tries the issue's takeover: load a controller of the
    shipped plugin at kp 1e6 (the highest stiffness osc_controller takes, one radian per 1 ms
    cycle; at 1e5 the disturbance observer's rate estimate damps it enough that it no longer runs
    away) and no damping into process 'control', then activate it. Both are
    refused ("not an operator of deployment 'controller-swap'"), and the status topic carries the
    count and the latest refusal naming 'intruder'. `singularis switch --load` as participant
    'walk-in' is refused the same way. The declared operator (`singularis switch`, participant
    'singularis/operator') is still answered: its switch to dls is done. At the end: exit 0, the
    warning names both senders and what they asked (3 requests), the loaded controller never
    existed, the switch log has the operator's one switch, the plant never saturated and its
    monitor never tripped.
  * DOMAIN + 1: the same deployment declaring the operator by GUID prefix only
    (<operator guid_prefix="…" load="true"/>): the intruder with that prefix is answered, loads
    and activates the hostile controller; the plant's safety monitor trips within a second, holds
    the arm for <safety hold_time> and ends the run: deploy exits 1 and its first failure names
    process 'plant', component 'plant' and the monitor's finding.
"""
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of, counter  # noqa: E402

exe, intruder, deploy_dir, domain = sys.argv[1], sys.argv[2], os.path.abspath(sys.argv[3]), int(sys.argv[4])
cli = CliCheck(exe, "deploy", "deploy.takeover")
check = cli.check
PREFIX = "01.0f.5a.5a.00.00.00.00.00.00.00.2a"

HOSTILE = """<component type="osc_controller" name="hostile" group="controllers" state="inactive">
  <trigger inputs="model regions ref state"/>
  <param name="law" value="osc"/>
  <param name="kp_position" value="1e6"/>
  <param name="kv_position" value="0"/>
  <param name="kp_orientation" value="1e6"/>
  <param name="kv_orientation" value="0"/>
  <param name="transfer_time" value="0"/>
  <input port="model" topic="model_state" qos="rt_state"/>
  <input port="regions" topic="region_state" qos="rt_state"/>
  <input port="ref" topic="task_reference" qos="rt_state"/>
  <input port="state" topic="joint_state" qos="rt_state"/>
  <output port="cmd" topic="torque" qos="rt_command"/>
</component>
"""

children = []


def start(cmd):
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    children.append(p)
    return p


def finish(p, timeout):
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        err += "\n(did not end within %d s: stopped)" % timeout
    return p.returncode, out, err


try:
    with tempfile.TemporaryDirectory() as tmp:
        hostile = os.path.join(tmp, "hostile.xml")
        with open(hostile, "w") as f:
            f.write(HOSTILE)
        # Without its budgets and with a 0.5 s lease (run_checks.copy_of): the subject is who may
        # operate; in a loaded fresh-clone run the shipped 50 ms lease ended the deployment after 2
        # cycles, before the intruder's requests.
        swap = copy_of(os.path.join(deploy_dir, "controller-swap.xml"), deploy_dir, tmp, budgets=False, lease="0.5")
        check('<operator participant="singularis/operator" load="true"/>' in open(swap).read(),
              "the shipped controller swap does not declare singularis switch as its operator")

        # ---- an undeclared intruder, a walk-in CLI, the declared operator ----
        dep = start([exe, "deploy", swap, "--domain", str(domain), "--duration", "60"])
        r = subprocess.run([intruder, "takeover", str(domain), hostile, "control", "intruder"], capture_output=True,
                           text=True, timeout=120)
        out = r.stdout
        check(r.returncode == 0, "intruder: exit %d (0: both refused), %r %r" % (r.returncode, out, r.stderr))
        check(re.search(r"load done=0 reason=refused: not an operator of deployment 'controller-swap': participant "
                        r"'intruder' \(guid [0-9a-f.]+\)", out), "the load was not refused naming the intruder: %r" % out)
        check(re.search(r"switch done=0 reason=refused: not an operator of deployment 'controller-swap'", out),
              "the switch was not refused: %r" % out)
        # The load is refused by the process it names ('control'), the switch of an unknown component
        # by the deployment's first process ('plant'): each counts what it refused.
        m = re.search(r"status control refused_requests (\d+) latest participant 'intruder' \(guid [0-9a-f.]+\): "
                      r"load request of component 'hostile' \(type 'osc_controller'\) into process 'control'", out)
        check(m is not None and int(m.group(1)) >= 1, "status topic of 'control': %r" % out)
        check(re.search(r"status plant refused_requests [1-9]\d* latest participant 'intruder' \(guid [0-9a-f.]+\): "
                        r"switch request \(activate 'hostile'", out), "status topic of 'plant': %r" % out)
        r = subprocess.run([exe, "switch", "--load", hostile, "--process", "control", "--domain", str(domain),
                            "--participant", "walk-in"], capture_output=True, text=True, timeout=120)
        check(r.returncode == 1 and "load refused" in r.stderr and "participant 'walk-in'" in r.stderr and
              "not an operator of deployment 'controller-swap'" in r.stderr,
              "switch --load as walk-in: exit %d, %r" % (r.returncode, r.stderr))
        r = subprocess.run([exe, "switch", "--activate", "dls", "--domain", str(domain)], capture_output=True,
                           text=True, timeout=120)
        check(r.returncode == 0 and "activated dls, deactivated paper" in r.stdout,
              "the declared operator: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
        time.sleep(1.0)
        dep.send_signal(signal.SIGINT)
        rc, _, err = finish(dep, 60)
        check(rc == 0, "deploy: exit %d: %s" % (rc, err[-2000:]))
        check(re.search(r"singularis deploy: warning: process 'control' refused 2 switch or load requests from outside "
                        r"the deployment:\n  1 x participant 'intruder' \(guid [0-9a-f.]+\): load request of component "
                        r"'hostile' \(type 'osc_controller'\) into process 'control' \(not an operator of deployment "
                        r"'controller-swap'.*\n  1 x participant 'walk-in' \(guid [0-9a-f.]+\): load request of component "
                        r"'hostile'", err), "no refusal warning of 'control' naming both senders: %s" % err[-2500:])
        check(re.search(r"singularis deploy: warning: process 'plant' refused 1 switch or load request from outside "
                        r"the deployment:\n  1 x participant 'intruder' \(guid [0-9a-f.]+\): switch request \(activate "
                        r"'hostile', deactivate \(none\)\)", err), "no refusal warning of 'plant': %s" % err[-2500:])
        check("hostile" not in err.split("process     component")[-1].split("(times in")[0],
              "the hostile controller appears in the report")
        check(re.search(r"switch group 'controllers' \(process 'control'\): 'dls' active since cycle \d+, 1 switches", err),
              "the switch log is not the operator's one switch: %s" % err[-1500:])
        check(counter(err, "saturated_steps") == 0 and counter(err, "safety_trips") == 0,
              "the arm was disturbed: saturated_steps %r, safety_trips %r" %
              (counter(err, "saturated_steps"), counter(err, "safety_trips")))

        # ---- a declared operator (by GUID prefix) that loads the hostile controller ----
        text = open(swap).read().replace('<operator participant="singularis/operator" load="true"/>',
                                         '<operator guid_prefix="%s" load="true"/>' % PREFIX)
        by_prefix = os.path.join(tmp, "by-prefix.xml")
        with open(by_prefix, "w") as f:
            f.write(text)
        dep = start([exe, "deploy", by_prefix, "--domain", str(domain + 1), "--duration", "60"])
        r = subprocess.run([intruder, "takeover", str(domain + 1), hostile, "control", "prefixed", PREFIX],
                           capture_output=True, text=True, timeout=120)
        check(r.returncode == 1 and "load done=1" in r.stdout and "switch done=1" in r.stdout,
              "the operator declared by prefix was not answered: exit %d %r %r" % (r.returncode, r.stdout, r.stderr))
        t0 = time.monotonic()
        rc, _, err = finish(dep, 60)
        # (The supervisor's headline; the plant's own line, from its child process, comes before it.)
        fails = [l for l in err.splitlines() if l.startswith("singularis deploy: process '") and " failed (" in l]
        check(rc == 1, "the hostile controller did not end the run: exit %d %s" % (rc, err[-2000:]))
        check(bool(fails) and fails[0].startswith("singularis deploy: process 'plant' failed (exit status 1): process "
                                                  "'plant' component 'plant' is in error: update() returned an error "
                                                  "at cycle") and "safety monitor at t = " in fails[0],
              "the headline does not name the plant's safety monitor: %s" % "\n".join(fails or [err[-2000:]]))
        held = counter(err, "safety_hold_steps")
        check(held is not None and held >= 450, "the plant held the arm for %r steps (hold_time 0.5 s)" % held)
        check(counter(err, "safety_trips") == 1, "safety_trips %r" % counter(err, "safety_trips"))
        print("deploy.takeover: the intruder and the walk-in refused; the prefixed operator's hostile controller "
              "stopped: %s (%.1f s after its switch)" % (fails[0][:400] if fails else "?", time.monotonic() - t0))
finally:
    for p in children:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGINT)
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
cli.finish()
