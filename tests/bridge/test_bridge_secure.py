#!/usr/bin/env python3
"""The bridge and the introspection verbs on a DDS-Security domain (docs/security.md), end to end
(ctest bridge.secure).

  test_bridge_secure.py EXE DEPLOY_DIR TOOLS_DIR DOMAIN      (uses DOMAIN and DOMAIN + 1)

  * a bad --keystore (a directory that is not a keystore, a missing one) for bridge, topic list,
    echo and hz: exit 2, one line naming the directory, nothing started (no output, the bridge
    writes no ready file).
  * DOMAIN: the lockstep split wrist crossing, secured (a copy with <security>, its keystore made by
    security init, as security.cli does; its first 2.5 s), run with deploy --record --extra-readers 1 beside two
    bridges started first, each with a Node client (tools/bridge-check, Foxglove's packages):
    one with --keystore (the recorder's identity), one without. Against the recording of the same
    run (bridge_support.check_against_recording, as bridge.live): every loop topic advertised with
    the recording's schema name and text, every received loop message byte for byte the recorded
    one of the same stamp, sent + dropped == taken, at least a tenth of every loop topic. The bridge
    without a keystore takes nothing (no loop topic advertised, 0 messages), and the run is
    undisturbed: its metrics JSON equals, exactly, that of the same deployment without security
    (run on DOMAIN + 1).
  * DOMAIN + 1: the shipped realtime split's secure twin (a copy, normal scheduler, no budgets,
    its own keystore) running: topic list --keystore lists every topic of the file with its type
    and a writer; topic echo joint_state --keystore --count 3 prints 3 decoded JSON samples of
    increasing cycles with plausible stamps (time = cycle x 1 ms, 6 finite joint positions and
    velocities); topic hz --keystore measures a rate (loose band); topic list without --keystore
    sees none of the deployment's topics while it runs.

Fast DDS 2.9's authentication sometimes stalls (docs/security.md, Limits): deploy starts a stalled
secure start again (its --extra-readers include the bridge, so a bridge that stalls is covered);
the tools are run again here, within deadlines, as security.cli runs its switch again.
"""
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of, secured  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bridge_support as support  # noqa: E402

exe, deploy_dir, tools_dir, domain = sys.argv[1], os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3]), int(sys.argv[4])
cli = CliCheck(exe, "bridge", "bridge.secure")
check = cli.check
LOOP = ["joint_state", "joint_state_truth", "model_state", "region_state", "task_reference", "torque"]
CLIENT = os.path.join(tools_dir, "bridge-check", "client.mjs")
MCAP_CHECK = os.path.join(tools_dir, "mcap-check", "check.mjs")
# The lockstep runs: the scenario's first 2.5 s (2501 cycles, the move towards the wrist singularity),
# not its 6.5 s: a secure lockstep cycle costs about three secure hops, and the test's time matters.
SHORT = ["--set", "plant.duration=2.5"]
children = []  # every process started in the background: ended in the finally below, even on failure


def run(*args, timeout=120):
    r = subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout)
    return r.returncode, r.stdout, r.stderr


def start(cmd):
    # A session of its own: on failure the whole group (a deploy's processes too) is ended.
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    children.append(p)
    return p


def run_deploy(*args, timeout=240):
    """run(), for a deploy: in `children` while it runs, so that a failure or SIGTERM of the test
    ends it (and its processes) with SIGINT."""
    p = start([exe, "deploy", *args])
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        return -1, "", "deploy did not end within %d s" % timeout
    return p.returncode, out, err


def end_all():
    for p in children:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in children:
        try:
            p.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            # Its group (a deploy's processes too) while its leader still exists: not a reused id.
            check(False, "%s did not end within 30 s of SIGINT: killed" % p.args[:3])
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
        except ValueError:  # its output was read already
            p.wait()
    children.clear()


def bad_keystores(tmp, rt_ks):
    junk = os.path.join(tmp, "junk")
    os.makedirs(junk)
    open(os.path.join(junk, "notes.txt"), "w").write("not a keystore\n")
    missing = os.path.join(tmp, "no-such-keystore")
    ready = os.path.join(tmp, "bad.ready")
    cases = [(junk, "no keystore.txt", ["bridge", "--port", "0", "--ready-file", ready, "--domain", str(domain)]),
             (missing, "no such directory", ["bridge", "--port", "0", "--ready-file", ready, "--domain", str(domain)]),
             (junk, "no keystore.txt", ["topic", "list", "--domain", str(domain)]),
             (missing, "no such directory", ["topic", "echo", "joint_state", "--domain", str(domain)]),
             (junk, "no keystore.txt", ["topic", "hz", "joint_state", "--domain", str(domain)])]
    for d, why, args in cases:
        rc, out, err = run(*args, "--keystore", d, timeout=60)
        lines = [l for l in err.splitlines() if l.strip()]
        check(rc == 2 and len(lines) == 1 and d in lines[0] and "not a Singularis keystore (%s)" % why in lines[0]
              and out == "", "%s --keystore %s: exit %d, expected 2 and one line naming it (%s): stdout %r stderr %r"
              % (" ".join(args[:2]), d, rc, why, out[-300:], err[-600:]))
        check(not os.path.exists(ready), "bridge --keystore %s wrote its ready file: it started" % d)
    check(os.listdir(junk) == ["notes.txt"] and not os.path.exists(missing), "a bad --keystore was written to")
    # An identity the keystore does not have: refused the same way.
    rc, out, err = run("topic", "list", "--domain", str(domain), "--keystore", rt_ks, "--identity", "nobody")
    check(rc == 2 and "tool/nobody" in err and rt_ks in err and out == "",
          "--identity nobody: exit %d %r %r" % (rc, out, err))


def bridges_on_the_secure_split(tmp, split, ks, plain_split):
    """Phase 1: a bridge with --keystore and one without, on the secure lockstep split."""
    node = shutil.which("node")
    for d in (CLIENT, MCAP_CHECK):
        if node is None or not os.path.isdir(os.path.join(os.path.dirname(d), "node_modules")):
            check(False, "node or %s/node_modules missing: run tools/setup.sh" % os.path.dirname(d))
            return
    rec, m_secure, m_plain = (os.path.join(tmp, f) for f in ("run.mcap", "secure.json", "plain.json"))
    # Without --deployment (which would bring its keystore): --keystore is the only way in; the
    # topics are found as their writers appear.
    sides = {}
    for side, extra in (("secure", ["--keystore", ks]), ("plain", [])):
        ready = os.path.join(tmp, side + ".bridge.ready")
        b = start([exe, "bridge", "--domain", str(domain), "--port", "0", "--ready-file", ready,
                   "--plugin", "singularis_components"] + extra)
        sides[side] = {"bridge": b, "ready": ready, "got": os.path.join(tmp, side + ".jsonl")}
    for side, s in sides.items():
        s["port"] = support.wait_file(check, s["ready"], s["bridge"], 60, "the %s bridge" % side)
        if s["port"] is None:
            return
    for side, s in sides.items():
        c_ready = os.path.join(tmp, side + ".client.ready")
        s["client"] = start([node, CLIENT, "ws://127.0.0.1:%s" % s["port"], s["got"], "--ready", c_ready])
        if support.wait_file(check, c_ready, s["client"], 60, "the Node client of the %s bridge" % side) is None:
            return
    # The writers wait for one reader beyond the recorder before cycle 0: the secure bridge's.
    t0 = time.monotonic()
    rc, out, err = run_deploy(split, "--domain", str(domain), "--record", rec, "--extra-readers", "1",
                       "--metrics", m_secure, "--quiet", *SHORT, timeout=240)
    t_secure, stalls = time.monotonic() - t0, err.count("the secure start stalled")
    check(rc == 0, "the secure deployment failed (%d): %s" % (rc, err[-2000:]))
    for side, s in sides.items():
        # On SIGINT the bridge sends what it has queued (up to 5 s), then closes: the client ends.
        s["out"], s["err"] = support.stop(check, s["bridge"], signal.SIGINT, 60)
        try:
            s["client"].communicate(timeout=60)
        except subprocess.TimeoutExpired:
            check(False, "the Node client of the %s bridge did not end when the bridge closed" % side)
            return
        check(s["bridge"].returncode == 0, "%s bridge exit %s: %s" % (side, s["bridge"].returncode, s["err"][-1500:]))
        check(s["client"].returncode == 0, "%s bridge's client exit %s" % (side, s["client"].returncode))
        s["table"], s["last"] = support.summary_counts(s["out"])
        check(s["last"] is not None and int(s["last"].group(1)) == 1,
              "%s bridge: summary line (1 client expected): %s" % (side, s["out"][-800:]))
        s["received"], s["summary"] = support.read_jsonl(s["got"])
        check(s["summary"] is not None, "the %s bridge's client wrote no summary" % side)
        if s["summary"] is None:
            return

    sec, pl = sides["secure"], sides["plain"]
    check(sec["summary"]["decodeErrors"] == 0, "%d messages did not decode" % sec["summary"]["decodeErrors"])
    info = sec["summary"]["serverInfo"] or {}
    check(info.get("name") == "singularis bridge" and info.get("metadata", {}).get("domain") == str(domain),
          "serverInfo: %s" % info)
    n_got, n_rec = support.check_against_recording(check, node, MCAP_CHECK, rec, sec["received"], sec["summary"],
                                                   sec["table"], LOOP)
    # The bridge without a keystore: not one topic of the deployment, not one message.
    plain_topics = sorted(c["topic"] for c in pl["summary"]["channels"])
    check(not (set(plain_topics) & set(LOOP)) and not any(t.startswith("singularis/") for t in plain_topics),
          "the bridge without --keystore advertised %s" % plain_topics)
    check(len(pl["received"]) == 0 and all(v[0] == 0 for v in pl["table"].values()),
          "the bridge without --keystore took %d messages: %s" % (len(pl["received"]), pl["table"]))
    check(pl["last"] is not None and pl["last"].group(2) == "0",
          "the bridge without --keystore: %s" % (pl["last"].group(0) if pl["last"] else None))
    # Undisturbed: the same deployment without security, alone, computes the same metrics.
    rc, out, err = run_deploy(plain_split, "--domain", str(domain + 1), "--metrics", m_plain, "--quiet", *SHORT,
                       timeout=240)
    check(rc == 0, "the plain reference run failed (%d): %s" % (rc, err[-1500:]))
    if os.path.isfile(m_secure) and os.path.isfile(m_plain):
        check(json.load(open(m_secure)) == json.load(open(m_plain)),
              "the secure run's metrics differ from the plain run's:\n%s\n%s" % (open(m_secure).read()[:1500],
                                                                              open(m_plain).read()[:1500]))
    else:
        check(False, "a metrics file is missing")
    print("bridge.secure: secure lockstep run %.1f s (%d stalled starts made again); the --keystore bridge's client "
          "got %d of %d recorded loop messages (%s); the bridge without: %s; compared and the plain run done %.1f s "
          "later" % (t_secure, stalls, n_got, n_rec, sec["last"].group(0), pl["last"].group(0) if pl["last"] else "?",
                     time.monotonic() - t0 - t_secure))


def introspection_on_the_secure_realtime_split(tmp, rt, rt_ks):
    """Phase 2: topic list|echo|hz with and without --keystore beside the secure realtime split."""
    d = str(domain + 1)
    root = ET.parse(rt).getroot()
    want = {t.get("name"): "singularis::msg::" + t.get("type") for t in root.findall("topic")}
    want[root.find("status").get("topic")] = "singularis::msg::ComponentStatus"
    typed = ["--plugin", "singularis_components"]  # the types, without the deployment (and its keystore)
    # The tools are what this phase checks, not the secure realtime loop's timing: its liveliness
    # lease is widened from 50 ms to 0.5 s, so that a stall of a loaded 2-core machine (security
    # doubles the loop's cost: docs/security.md) does not end the run while echo and hz read it.
    rt_tools = rt[:-len(".xml")] + "-tools.xml"
    with open(rt) as f:
        text = f.read()
    with open(rt_tools, "w") as f:
        f.write(text.replace('<liveliness lease="0.05"/>', '<liveliness lease="0.5"/>'))
    dep = start([exe, "deploy", rt_tools, "--domain", d, "--quiet", "--duration", "90", "--set", "plant.duration=90"])
    t0 = time.monotonic()
    # Until every topic of the file has a writer (the secure start, with deploy's retries, and a
    # tool's own handshakes, take their time on a loaded machine).
    seen, deadline = {}, time.monotonic() + 75
    while time.monotonic() < deadline and dep.poll() is None:
        rc, out, err = run("topic", "list", "--keystore", rt_ks, "--domain", d, "--wait", "2", "--json")
        check(rc == 0, "topic list --keystore: exit %d %s" % (rc, err[-600:]))
        if rc != 0:
            return
        seen = {t["topic"]: t for t in json.loads(out)["topics"]}
        if all(n in seen and seen[n]["types"] == [typ] and seen[n]["writers"] for n, typ in want.items()):
            break
    missing = {n: seen.get(n, {}).get("types") for n in want
               if not (n in seen and seen[n]["types"] == [want[n]] and seen[n]["writers"])}
    check(not missing, "topic list --keystore: topics without a writer of the file's type: %s (deploy %s)"
          % (missing, "running" if dep.poll() is None else "ended: %s" % dep.communicate()[1][-1500:]))
    if missing:
        return
    t_list = time.monotonic() - t0
    samples = []
    for _ in range(3):  # a stalled handshake of echo's own participant: run it again
        rc, out, err = run("topic", "echo", "joint_state", "--keystore", rt_ks, "--domain", d, "--count", "3",
                           "--wait", "20", *typed, timeout=90)
        if rc == 0:
            break
    check(rc == 0, "topic echo --keystore: exit %d %s" % (rc, err[-800:]))
    try:
        samples = [json.loads(line) for line in out.splitlines()]
    except ValueError as e:
        check(False, "topic echo printed what is not JSON (%s): %s" % (e, out[:600]))
    check(len(samples) == 3, "topic echo --count 3 printed %d lines: %s" % (len(samples), out[:600]))
    cycles = []
    for s in samples:
        st, dof = s.get("stamp", {}), s.get("dof")
        ok = isinstance(st.get("cycle"), int) and abs(st.get("time", -1) - st["cycle"] * 0.001) < 1e-9 and dof == 6
        ok = ok and all(isinstance(x, float) and math.isfinite(x) for k in ("q", "qd") for x in s.get(k, [None]))
        ok = ok and len(s.get("q", [])) >= dof and any(x != 0.0 for x in s["q"][:dof])
        check(ok, "topic echo: not a plausible joint_state (stamp time = cycle x 1 ms, dof 6, finite q, qd): %s"
              % json.dumps(s)[:600])
        cycles.append(st.get("cycle"))
    check(len(cycles) == 3 and cycles == sorted(set(cycles)), "topic echo: cycles %s not increasing" % cycles)
    for _ in range(3):
        rc, out, err = run("topic", "hz", "joint_state", "--keystore", rt_ks, "--domain", d, "--duration", "2",
                           "--wait", "20", "--json", *typed, timeout=90)
        if rc == 0:
            break
    hz = json.loads(out) if rc == 0 else {}
    # Loose: the secure realtime split on a loaded machine falls behind its 1 kHz (docs/security.md).
    check(rc == 0 and hz.get("samples", 0) >= 100 and 50 <= hz["reception"]["rate_hz"] <= 1500,
          "topic hz --keystore: exit %d %s %s (the deployment %s)" % (rc, out[-600:], err[-600:],
          "runs" if dep.poll() is None else "ended: %s" % dep.communicate()[1][-1500:]))
    # Without a keystore: nothing of the deployment, which runs (echo and hz just read it).
    rc, out, err = run("topic", "list", "--domain", d, "--wait", "3", "--json")
    plain = sorted(t["topic"] for t in json.loads(out)["topics"]) if rc == 0 else None
    check(rc == 0 and plain is not None and not (set(plain) & set(want)) and
          not any(t.startswith("singularis/") for t in plain),
          "topic list without --keystore: exit %d, topics %s" % (rc, plain))
    check(dep.poll() is None, "the secure realtime deployment ended before the checks did")
    dep.send_signal(signal.SIGINT)
    try:
        _, err = dep.communicate(timeout=60)
        check(dep.returncode == 0, "the secure realtime deployment, stopped by SIGINT: exit %d %s"
              % (dep.returncode, err[-1500:]))
    except subprocess.TimeoutExpired:
        check(False, "the secure realtime deployment did not end within 60 s of SIGINT")
    print("bridge.secure: topic list --keystore saw the %d topics after %.1f s; echo cycles %s; hz %s samples, "
          "%.0f Hz; topic list without a keystore: %s; %.1f s in all" % (
              len(want), t_list, cycles, hz.get("samples"), hz.get("reception", {}).get("rate_hz", 0), plain,
              time.monotonic() - t0))


# SIGTERM (a ctest timeout, a user) ends the test through the finally below: no child left.
signal.signal(signal.SIGTERM, lambda *_: sys.exit("bridge.secure: terminated"))
tmp = tempfile.mkdtemp(prefix="bridge-secure-")
try:
    split = secured(os.path.join(deploy_dir, "wrist-crossing-split.xml"), deploy_dir, tmp, "split", budgets=False)
    plain_split = os.path.join(tmp, "nobudget-wrist-crossing-split.xml")  # copy_of's, beside it: no <security>
    ks = os.path.join(tmp, "ks-split")
    rt = copy_of(os.path.join(deploy_dir, "wrist-crossing-realtime-split-secure.xml"), deploy_dir, tmp,
                 scheduling=False, budgets=False)
    rt_ks = os.path.join(tmp, "keystores", "wrist-crossing-split-realtime-secure")
    check("<security " not in open(plain_split).read(), "the plain copy has <security> (test bug)")
    for f, k in ((split, ks), (rt, rt_ks)):
        rc, out, err = run("security", "init", f)
        check(rc == 0 and "created" in out and os.path.isfile(os.path.join(k, "keystore.txt")),
              "security init %s: %d %s %s" % (f, rc, out, err))
    if not cli.failures:
        bad_keystores(tmp, rt_ks)
        bridges_on_the_secure_split(tmp, split, ks, plain_split)
        end_all()
        introspection_on_the_secure_realtime_split(tmp, rt, rt_ks)
finally:
    end_all()
    shutil.rmtree(tmp, ignore_errors=True)
cli.finish()
