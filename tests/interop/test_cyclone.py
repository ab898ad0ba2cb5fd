#!/usr/bin/env python3
"""A Cyclone DDS program joins Singularis deployments as their declared <external> endpoints
(docs/foreign-participants.md), end to end: real processes, two DDS implementations.

  test_cyclone.py EXE CYCLONE_PEER DEPLOY_DIR HOLD_XML DOMAIN      (uses DOMAIN .. DOMAIN + 3)

  * reader: a copy of deploy/wrist-crossing.xml with <external topic="joint_state" role="reader">;
    cyclone_peer reads every joint_state sample of the run: one per cycle, each equal (to the
    CSV's 10 significant digits) to the measured angles of `singularis sim` of the same scenario
    and controller (an independent run without DDS, which the deployment reproduces cycle for
    cycle).
  * controller: HOLD_XML (the plant and the kinematics, torque written from outside);
    cyclone_peer closes the lockstep loop with a gravity-compensated PD hold: the run completes,
    the plant applied a command in every step (no hold, no missing or foreign command, no
    change of source) and the arm stays near its start; the same loop with the Cyclone law's
    torque zero (no gravity compensation, no PD) lets the arm fall: the plant applies what Cyclone
    writes.
  * a Cyclone torque writer offering BEST_EFFORT (the plant's reader requests RELIABLE): the
    deployment fails within its match_timeout, naming the unmatched port, whom it waits for, the
    RELIABILITY policy and the Cyclone participant by its name.
  * a Cyclone torque writer offering only XCDR2: the deployment fails within its match_timeout
    (the match, or cycle 0 that never completes), naming the data representation and the
    Cyclone participant (Fast DDS 2.9 matches the writer but never delivers its samples); `topic
    echo` of that writer ends at once, naming the writer and its representation.
"""
import csv
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of  # noqa: E402

exe, peer, deploy_dir, hold_xml, base = (sys.argv[1], sys.argv[2], os.path.abspath(sys.argv[3]),
                                         os.path.abspath(sys.argv[4]), int(sys.argv[5]))
cli = CliCheck(exe, "deploy", "interop.cyclone")
check = cli.check


def counter(err, component, name):
    m = re.search(r"^  %s: .*\b%s (\d+)" % (re.escape(component), name), err, re.M)
    return int(m.group(1)) if m else None


def run_with_peer(peer_args, deployment, domain, stop_peer=False):
    """Runs the deployment with cyclone_peer beside it; stop_peer: the peer is stopped when the
    deployment has ended (it would wait for a match that cannot come)."""
    p = subprocess.Popen([peer] + peer_args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        r = subprocess.run([exe, "deploy", deployment, "--domain", str(domain)], capture_output=True, text=True,
                           timeout=240)
        if stop_peer:
            p.terminate()
        pout, perr = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    return r, p.returncode, pout, perr


with tempfile.TemporaryDirectory() as tmp:
    # ---- a Cyclone reader of joint_state ----
    crossing = copy_of(os.path.join(deploy_dir, "wrist-crossing.xml"), deploy_dir, tmp, scheduling=False,
                       budgets=False)
    text = open(crossing).read()
    last_topic = list(re.finditer(r"^\s*<topic [^>]*/>\n", text, re.M))[-1]  # <external> follows the topics
    text = (text[:last_topic.end()] +
            '  <external topic="joint_state" role="reader" qos="lockstep" name="cyclone reader"/>\n' +
            text[last_topic.end():])
    check("<external " in text, "could not declare the external reader in the copy of wrist-crossing.xml")
    open(crossing, "w").write(text)
    # (the reader ends 10 s after the last sample: a pause of a loaded machine is not the run's end)
    r, prc, pout, perr = run_with_peer(["read", str(base), "10"], crossing, base)
    check(r.returncode == 0, "wrist-crossing with a Cyclone reader: exit %d: %s" % (r.returncode, r.stderr))
    check(prc == 0, "cyclone_peer read: exit %r: %s" % (prc, perr))
    states = {}
    for line in pout.splitlines():
        f = line.split()
        if f and f[0] == "state":
            check(int(f[1]) not in states, "cycle %s read twice" % f[1])
            states[int(f[1])] = [float(x) for x in f[2:]]
    sim_csv = os.path.join(tmp, "sim.csv")
    s = subprocess.run([exe, "sim", "--scenario", os.path.join(deploy_dir, "scenarios", "wrist-crossing.xml"),
                        "--controller", "paper", "--csv", sim_csv], capture_output=True, text=True, timeout=240)
    check(s.returncode == 0, "sim: exit %d: %s" % (s.returncode, s.stderr))
    rows = list(csv.DictReader(open(sim_csv))) if s.returncode == 0 else []
    steps = counter(r.stderr, "plant", "steps")
    print("Cyclone read %d joint_state samples; the plant stepped %s times; sim wrote %d rows" %
          (len(states), steps, len(rows)))
    check(steps is not None and steps > 1000, "the plant's steps: %r: %s" % (steps, r.stderr))
    # From the first cycle it read to the last, every cycle exactly once. The first is 0 unless
    # Cyclone discovered the deployment more than the deployment's 1 s settle after the deployment
    # discovered it (a VOLATILE reader drops what was sent before it matched the writer on its side,
    # which the deployment cannot observe: docs/foreign-participants.md, "Match before the first
    # answer"): seen once in a loaded full suite (first 1). At most 1000 cycles may be missed.
    first = min(states) if states else None
    check(steps is not None and first is not None and sorted(states) == list(range(first, steps + 1)),
          "Cyclone did not read cycles %r..%r exactly once each (read %d, last %r)" %
          (first, steps, len(states), max(states) if states else None))
    check(first is not None and first <= 1000, "Cyclone's first cycle read: %r (more than 1000 cycles missed)" % first)
    if first:
        print("Cyclone's first cycle read: %d (it matched the deployment's writer late)" % first)
    compared = 0
    for row in rows:
        k = int(round(float(row["t"]) / 0.001))
        if k not in states:
            continue
        qm = [float(row["qm%d" % (j + 1)]) for j in range(6)]
        worst = max(abs(a - b) / max(1.0, abs(b)) for a, b in zip(states[k][:6], qm))
        if len(states[k]) != 6 or worst > 1e-9:
            check(False, "cycle %d: Cyclone read q %r, sim measured %r" % (k, states[k], qm))
            break
        compared += 1
    moved = max(abs(states[max(states)][j] - states[first][j]) for j in range(6)) if states else 0.0
    check(moved > 0.1, "the arm moved only %g rad: nothing to compare" % moved)
    check(compared > 1000, "compared only %d cycles with sim" % compared)

    # ---- a Cyclone controller closes the loop ----
    r, prc, pout, perr = run_with_peer(["control", str(base + 1), "3", "100", "20", "1"], hold_xml, base + 1)
    check(r.returncode == 0, "cyclone-hold: exit %d: %s" % (r.returncode, r.stderr))
    check(prc == 0, "cyclone_peer control: exit %r: %s" % (prc, perr))
    steps = counter(r.stderr, "plant", "steps")
    answered = re.search(r"^answered (\d+)$", pout, re.M)
    dev = re.search(r"^max_deviation (\S+)$", pout, re.M)
    print("the plant stepped %s times; Cyclone answered %s states; largest deviation %s rad" %
          (steps, answered and answered.group(1), dev and dev.group(1)))
    check(steps == 1000, "the plant's steps: %r (1 s at 1 ms): %s" % (steps, r.stderr))
    check(answered is not None and int(answered.group(1)) >= 1000, "Cyclone answered: %s" % pout)
    for name in ("foreign_commands", "commands_missing", "hold_steps", "cycles_without_command",
                 "cycles_with_two_commands", "source_changes"):
        v = counter(r.stderr, "plant", name)
        check(v == 0, "plant %s = %r, expected 0: %s" % (name, v, r.stderr))
    check(dev is not None and float(dev.group(1)) < 0.01,
          "the arm was not held near its start: largest deviation %s rad" % (dev and dev.group(1)))
    check("incompatible" not in r.stderr, "incompatible QoS reported: %s" % r.stderr)

    # ---- the same loop, the Cyclone law's torque zero: the arm falls ----
    r, prc, pout, perr = run_with_peer(["control", str(base + 2), "3", "0", "0", "0"], hold_xml, base + 2)
    dev = re.search(r"^max_deviation (\S+)$", pout, re.M)
    print("with zero torque from Cyclone: exit %d, largest deviation %s rad" % (r.returncode, dev and dev.group(1)))
    check(r.returncode == 0 and prc == 0, "zero-torque loop: exit %d / %r: %s %s" % (r.returncode, prc, r.stderr, perr))
    check(dev is not None and float(dev.group(1)) > 0.1,
          "with zero torque the arm did not fall: largest deviation %s rad" % (dev and dev.group(1)))

    # ---- a Cyclone writer of the wrong reliability ----
    short = os.path.join(tmp, "cyclone-hold-short.xml")
    text = open(hold_xml).read().replace('match_timeout="30"', 'match_timeout="8"')
    text = text.replace('"../../deploy/', '"%s/' % deploy_dir)
    open(short, "w").write(text)
    r, prc, pout, perr = run_with_peer(["control", str(base + 3), "1", "100", "20", "1", "best_effort"], short,
                                       base + 3, stop_peer=True)
    err = r.stderr
    check(r.returncode == 1, "a best-effort Cyclone controller: exit %d, expected 1: %s" % (r.returncode, err))
    check("not every writer and reader matched within 8" in err, "no match timeout reported: %s" % err)
    check("component 'plant' port 'cmd': 0 of 1 writers of topic 'torque' matched (it waits for 1 external "
          "writer 'cyclone controller' (" in err, "the unmatched port and whom it waits for not named: %s" % err)
    check("DDS found an incompatible RELIABILITY QoS" in err, "the policy is not named: %s" % err)
    check(re.search(r"writer of participant 'cyclone peer' \(guid [0-9a-f.]{35}\) offers BEST_EFFORT", err) is not None,
          "the Cyclone participant is not named: %s" % err)
    check("singularis: warning: process 'main' component 'plant' port 'cmd': topic 'torque': DDS found an "
          "incompatible RELIABILITY QoS" in err, "no warning while waiting: %s" % err)

    # ---- a Cyclone writer offering only XCDR2: its torque never reaches the plant (Fast DDS 2.9
    # reads XCDR1 only); the run ends within the start bound naming the input and the writer ----
    r, prc, pout, perr = run_with_peer(["control", str(base + 3), "1", "100", "20", "1", "xcdr2"], short,
                                       base + 3, stop_peer=True)
    err = r.stderr
    print("an XCDR2-only Cyclone controller: exit %d: %s" % (r.returncode, err.strip().splitlines()[-1:]))
    check(r.returncode == 1, "an XCDR2-only Cyclone controller: exit %d, expected 1: %s" % (r.returncode, err))
    check(("DATA_REPRESENTATION" in err or "XCDR2 only" in err) and "cyclone peer" in err,
          "the data representation or the Cyclone writer is not named: %s" % err)

    # ---- topic echo of that writer: Fast DDS matches it but never delivers its samples; echo
    # says why at once instead of waiting for ever ----
    p = subprocess.Popen([peer, "control", str(base + 3), "1", "100", "20", "1", "xcdr2"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        e = subprocess.run([exe, "topic", "echo", "torque", "--deployment", short, "--domain", str(base + 3),
                            "--wait", "3", "--count", "1"], capture_output=True, text=True, timeout=60)
    finally:
        p.kill()
        p.communicate()
    print("topic echo of the XCDR2-only writer: exit %d: %s" % (e.returncode, e.stderr.strip()[:400]))
    check(e.returncode == 1 and e.stdout == "", "topic echo: exit %d, stdout %r" % (e.returncode, e.stdout))
    check(re.search(r"no writer of topic 'torque' \(type '[^']+'\) can be read: none offers the XCDR1 data "
                    r"representation", e.stderr) is not None, "echo does not say why it cannot read: %s" % e.stderr)
    check(re.search(r"writer seen: participant 'cyclone peer' \(guid [0-9a-f.]{35}\) offers RELIABLE.*data "
                    r"representation XCDR2 only", e.stderr) is not None,
          "echo does not name the writer and its representation: %s" % e.stderr)

cli.finish()
