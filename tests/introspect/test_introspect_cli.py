#!/usr/bin/env python3
"""singularis describe and topic list|echo|hz end to end (ctest introspect.*).

Usage: test_introspect_cli.py SINGULARIS SOURCE_DIR MODE DOMAIN

  describe  every component type of the robot plugin, with every port the shipped deployment
            files bind on it (their direction) and every parameter they set; text and Markdown run
  list      a lockstep split deployment (240 s shuttle) on DOMAIN: topic list shows each of its
            topics with the type the file declares and the writer and reader counts derived from
            the file (one DDS writer per <output>; one DDS reader per <input>, except an input fed
            by the shared executor of its own process, whose topic's writers are all in that process)
  echo      the same deployment recorded (deploy --record): topic echo joint_state --count 5 gives
            5 JSON objects equal, value for value, to the recorded samples of the same cycles as
            tools/mcap-check (@foxglove/omgidl-serialization) decodes them
  hz        the realtime split wrist crossing under the normal scheduler: topic hz joint_state's
            mean period equals the one computed from the reception times it wrote (--times), and its
            rate lies in a loose band (250-1500 Hz around the 1 kHz loop; not a timing assertion)
  controllers  the shipped controller swap (under the normal scheduler): list-controllers shows
            the file's switch group with paper active and dls, reduced_null inactive; after
            switch --activate dls, switch --list shows dls active and paper inactive
  errors    unknown topic: exit 1 after --wait with a message naming it; bad options: exit 2
"""
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

SINGULARIS, SRC, MODE, DOMAIN = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
DEPLOY = os.path.join(SRC, "deploy")
sys.path.insert(0, os.path.join(SRC, "tests", "support"))
import run_checks  # noqa: E402

TYPES_DDS = "singularis::msg::"


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(args, timeout=60, check=True):
    p = subprocess.run([SINGULARIS] + args, capture_output=True, text=True, timeout=timeout)
    if check and p.returncode != 0:
        fail("%s: exit %d\n%s%s" % (" ".join(args), p.returncode, p.stdout, p.stderr))
    return p


def shuttle_split(tmp):
    """The lockstep split wrist crossing driving the 240 s shuttle (long enough to look at)."""
    text = open(os.path.join(DEPLOY, "wrist-crossing-split.xml")).read()
    text = text.replace('value="scenarios/wrist-crossing.xml"',
                        'value="%s"' % os.path.join(SRC, "tests", "switch", "shuttle-240s.xml"))
    text = run_checks.absolutise(text, DEPLOY)
    path = os.path.join(tmp, "shuttle-split.xml")
    open(path, "w").write(text)
    return path


def start(args):
    return subprocess.Popen([SINGULARIS] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def stop(p):
    if p.poll() is None:
        p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    return out, err


def expected_counts(path):
    """topic -> (type, writers, readers), from the deployment file alone."""
    root = ET.parse(path).getroot()
    if root.get("time_mode", "lockstep") != "lockstep":
        fail("the rule below assumes lockstep")
    types = {t.get("name"): t.get("type") for t in root.findall("topic")}
    outputs, inputs = [], []  # (process, topic), (process, topic, port, component)
    for proc in root.findall("process"):
        if proc.get("executor", "shared") != "shared":
            fail("the rule below assumes shared executors")
        for comp in proc.findall("component"):
            if comp.find("scheduling") is not None:
                fail("the rule below assumes no component thread of its own")
            outputs += [(proc.get("name"), o.get("topic")) for o in comp.findall("output")]
            inputs += [(proc.get("name"), i.get("topic"), i.get("port"), comp) for i in comp.findall("input")]

    def written_here(topic, proc):
        writers = [p for p, t in outputs if t == topic]
        return bool(writers) and all(w == proc for w in writers)

    def local(proc, topic, port, comp):
        # Written on the reader's executor; and, for a trigger input (lockstep: none may lose a
        # cycle), only if every trigger input of its component is (docs/framework.md, "One process").
        if not written_here(topic, proc):
            return False
        trigger = (comp.find("trigger").get("inputs") or "").split() if comp.find("trigger") is not None else []
        if port not in trigger:
            return True
        topics = {i.get("port"): i.get("topic") for i in comp.findall("input")}
        return all(written_here(topics[t], proc) for t in trigger)

    out = {}
    for topic, typ in types.items():
        writers = [p for p, t in outputs if t == topic]
        readers = [p for p, t, port, comp in inputs if t == topic and not local(p, t, port, comp)]
        out[topic] = (typ, len(writers), len(readers))
    return out


def mode_describe():
    doc = json.loads(run(["describe", "--plugin", "singularis_components", "--json"]).stdout)
    types = {t["type"]: t for t in doc["component_types"]}
    # The six types the robot plugin's README names.
    want = {"kinematics", "region_detector", "trajectory", "osc_controller", "ode_plant", "metrics"}
    if set(types) != want:
        fail("describe lists %s, the plugin has %s" % (sorted(types), sorted(want)))
    checked = 0
    for f in sorted(os.listdir(DEPLOY)):
        if not f.endswith(".xml"):
            continue
        for comp in ET.parse(os.path.join(DEPLOY, f)).getroot().iter("component"):
            t = types[comp.get("type")]
            ports = {p["name"]: p for p in t["ports"]}
            params = {p["name"] for p in t["parameters"]}
            for tag, direction in (("input", "input"), ("output", "output")):
                for b in comp.findall(tag):
                    p = ports.get(b.get("port"))
                    if p is None or p["direction"] != direction:
                        fail("%s: %s port '%s' of %s not listed as %s" % (f, tag, b.get("port"), t["type"], direction))
                    checked += 1
            for par in comp.findall("param"):
                if par.get("name") not in params:
                    fail("%s: parameter '%s' of %s not listed" % (f, par.get("name"), t["type"]))
                checked += 1
    for t in types.values():
        for p in t["ports"]:
            if not p["type"] or not p["dds_type"].startswith(TYPES_DDS):
                fail("port %s.%s: type %r" % (t["type"], p["name"], p["dds_type"]))
        for p in t["parameters"]:
            if p["type"] not in ("double", "int", "bool", "string", "enum") or not p["description"]:
                fail("parameter %s.%s: %r" % (t["type"], p["name"], p))
    text = run(["describe", "--plugin", "singularis_components"]).stdout
    md = run(["describe", "--plugin", "singularis_components", "--markdown"]).stdout
    for name in want:
        if name not in text or "#### `%s`" % name not in md:
            fail("%s missing from the text or Markdown output" % name)
    print("describe: 6 types, %d bindings and parameters of the shipped deployments found" % checked)


def topic_list(domain, wait=2.0):
    return json.loads(run(["topic", "list", "--domain", domain, "--wait", str(wait), "--json"]).stdout)


def mode_list():
    with tempfile.TemporaryDirectory() as tmp:
        path = shuttle_split(tmp)
        want = expected_counts(path)
        # Lockstep runs as fast as it can (the 240 s shuttle in seconds): the plant runs on,
        # holding the arm, until the test stops it.
        dep = start(["deploy", path, "--domain", DOMAIN, "--set", "plant.duration=36000"])
        try:
            deadline, last = time.time() + 60, None
            while time.time() < deadline:
                seen = {t["topic"]: t for t in topic_list(DOMAIN)["topics"]}
                got = {n: (seen[n]["types"], len(seen[n]["writers"]), len(seen[n]["readers"])) for n in want if n in seen}
                last = got
                if all(got.get(n) == ([TYPES_DDS + typ], w, r) for n, (typ, w, r) in want.items()):
                    break
                if dep.poll() is not None:
                    fail("the deployment ended before topic list saw it: %s" % (dep.communicate()[1],))
            else:
                fail("topic list: %s, the file says %s" % (last, want))
            for n in want:
                for e in seen[n]["writers"] + seen[n]["readers"]:
                    if not re.fullmatch(r"singularis/wrist-crossing-split/(plant|estimation|control)", e["participant"]) \
                            or e["reliability"] not in ("RELIABLE", "BEST_EFFORT") or not e["guid"]:
                        fail("endpoint %r" % e)
            # A live tool's reader is best effort and volatile: it never makes the writers wait.
            hz = start(["topic", "hz", "joint_state", "--domain", DOMAIN, "--wait", "60"])
            try:
                deadline, tool = time.time() + 60, []
                while time.time() < deadline and not tool:
                    seen = {t["topic"]: t for t in topic_list(DOMAIN)["topics"]}
                    tool = [e for e in seen.get("joint_state", {}).get("readers", []) if e["participant"] == "singularis/topic"]
                if [(e["reliability"], e["durability"]) for e in tool] != [("BEST_EFFORT", "VOLATILE")]:
                    fail("topic hz's reader: %r" % tool)
            finally:
                out, err = stop(hz)
            if hz.returncode != 0 or "joint_state (reception times): average rate" not in out:
                fail("topic hz stopped by SIGINT: exit %s, %r %r" % (hz.returncode, out, err))
            # Discovery of every endpoint may take longer than one --wait on a loaded machine.
            deadline = time.time() + 60
            while time.time() < deadline:
                text = run(["topic", "list", "--domain", DOMAIN, "--wait", "5"]).stdout
                if re.search(r"^joint_state \[singularis::msg::JointState\]  1 writer, \d+ readers?$", text, re.M):
                    break
            if not re.search(r"^joint_state \[singularis::msg::JointState\]  1 writer, \d+ readers?$", text, re.M):
                fail("text output:\n" + text + "\nthe deployment: %r, exit %s" % (stop(dep), dep.returncode))
        finally:
            stop(dep)
    print("list: %d topics with their types and counts: %s" % (len(want), want))


def mode_echo():
    with tempfile.TemporaryDirectory() as tmp:
        path = shuttle_split(tmp)
        mcap = os.path.join(tmp, "run.mcap")
        dep = start(["deploy", path, "--domain", DOMAIN, "--quiet", "--duration", "120", "--record", mcap])
        try:
            echo = run(["topic", "echo", "joint_state", "--count", "5", "--domain", DOMAIN, "--wait", "60",
                        "--deployment", path], timeout=120)
        finally:
            out, err = stop(dep)
        lines = echo.stdout.splitlines()
        if len(lines) != 5:
            fail("echo printed %d lines:\n%s" % (len(lines), echo.stdout))
        samples = [json.loads(x) for x in lines]
        check = subprocess.run(["node", os.path.join(SRC, "tools", "mcap-check", "check.mjs"), mcap],
                               capture_output=True, text=True, timeout=120)
        if check.returncode != 0:
            fail("mcap-check: " + check.stderr)
        recorded = {}
        for line in check.stdout.splitlines():
            r = json.loads(line)
            if r.get("topic") == "joint_state":
                recorded[int(r["message"]["stamp"]["cycle"])] = r["message"]
        for s in samples:
            k = s["stamp"]["cycle"]
            if k not in recorded:
                fail("echo's cycle %d is not in the recording (%d joint_state samples)" % (k, len(recorded)))
            rec = json.loads(json.dumps(recorded[k]), parse_int=int)
            rec["stamp"]["cycle"] = int(rec["stamp"]["cycle"])
            diff = run_checks.close(s, rec)
            if diff or list(s) != list(rec):
                fail("cycle %d: echo %s vs recording %s: %s" % (k, s, rec, diff))
    print("echo: 5 samples (cycles %s) equal the recording's, field by field" % [s["stamp"]["cycle"] for s in samples])


def mode_hz():
    with tempfile.TemporaryDirectory() as tmp:
        path = run_checks.copy_of(os.path.join(DEPLOY, "wrist-crossing-realtime-split.xml"), DEPLOY, tmp,
                                  scheduling=False, budgets=False)
        times = os.path.join(tmp, "times.csv")
        # The plant runs 60 s (past the scenario's 6.5 s the arm is held): hz's 3 s window lies
        # inside the run however long the start takes.
        dep = start(["deploy", path, "--domain", DOMAIN, "--quiet", "--duration", "60", "--set", "plant.duration=60"])
        try:
            hz = run(["topic", "hz", "joint_state", "--domain", DOMAIN, "--wait", "30", "--duration", "3",
                      "--json", "--times", times, "--plugin", "singularis_components"], timeout=120)
        finally:
            stop(dep)
        r = json.loads(hz.stdout)
        rx = [int(l.split(",")[0]) for l in open(times).read().splitlines()[1:]]
        if len(rx) != r["samples"] or len(rx) < 100:
            fail("%d reception times, %d samples" % (len(rx), r["samples"]))
        periods = [(b - a) * 1e-9 for a, b in zip(rx, rx[1:])][-r["reception"]["window"]:]
        mean = sum(periods) / len(periods)
        if abs(mean - r["reception"]["mean_s"]) > 1e-9 or abs(min(periods) - r["reception"]["min_s"]) > 1e-9 \
                or abs(max(periods) - r["reception"]["max_s"]) > 1e-9:
            fail("hz says %s, the times give mean %g min %g max %g" % (r["reception"], mean, min(periods), max(periods)))
        # Loose: under the normal scheduler on a loaded 2-core machine the plant falls behind its
        # 1 kHz deadlines (a run beside two builds: 1794 deadlines missed in 6207 steps, hz 808 Hz).
        if not 250 <= r["reception"]["rate_hz"] <= 1500:
            fail("rate %g Hz outside 250-1500" % r["reception"]["rate_hz"])
    print("hz: %d samples, %.1f Hz, mean period %.6f s equals the reception times'" %
          (r["samples"], r["reception"]["rate_hz"], mean))


def controller_states(path, cmd):
    r = run(cmd + ["--deployment", path, "--domain", DOMAIN, "--wait", "30", "--json"], timeout=90)
    doc = json.loads(r.stdout)
    return {g: {c["name"]: c["state"] for c in cs} for g, cs in doc["groups"].items()}


def mode_controllers():
    with tempfile.TemporaryDirectory() as tmp:
        path = run_checks.copy_of(os.path.join(DEPLOY, "controller-swap.xml"), DEPLOY, tmp,
                                  scheduling=False, budgets=False)
        # The groups the file declares, and who starts active.
        want = {}
        for comp in ET.parse(path).getroot().iter("component"):
            if comp.get("group"):
                want.setdefault(comp.get("group"), {})[comp.get("name")] = comp.get("state", "active")
        if want != {"controllers": {"paper": "active", "dls": "inactive", "reduced_null": "inactive"}}:
            fail("controller-swap.xml declares %s" % want)
        dep = start(["deploy", path, "--domain", DOMAIN, "--quiet", "--duration", "120"])
        try:
            before = controller_states(path, ["list-controllers"])
            if before != want:
                fail("list-controllers before the switch: %s, the file says %s" % (before, want))
            text = run(["list-controllers", "--deployment", path, "--domain", DOMAIN, "--wait", "30"], timeout=90).stdout
            if not re.search(r"^controllers:\n(  \S+  osc_controller  (active|inactive)  \(process control, since cycle \d+\)\n){3}$",
                             text):
                fail("text output:\n" + text)
            sw = run(["switch", "--activate", "dls", "--domain", DOMAIN], timeout=90)
            if "activated dls, deactivated paper" not in sw.stdout:
                fail("switch: %r" % sw.stdout)
            # The status period is 1 s: wait for a report that shows the switch.
            after, deadline = None, time.time() + 60
            while time.time() < deadline:
                after = controller_states(path, ["switch", "--list"])
                if after["controllers"]["dls"] == "active":
                    break
            expected = {"controllers": {"paper": "inactive", "dls": "active", "reduced_null": "inactive"}}
            if after != expected:
                fail("switch --list after the switch: %s, expected %s" % (after, expected))
        finally:
            stop(dep)
    print("controllers: %s before, %s after switch --activate dls" % (before, after))


def mode_errors():
    p = run(["topic", "echo", "no_such_topic", "--domain", DOMAIN, "--wait", "1"], check=False)
    if p.returncode != 1 or "no writer of topic 'no_such_topic' on domain %s within 1 s" % DOMAIN not in p.stderr:
        fail("unknown topic: exit %d, %r" % (p.returncode, p.stderr))
    p = run(["topic", "hz", "no_such_topic", "--domain", DOMAIN, "--wait", "0.5"], check=False)
    if p.returncode != 1 or "no_such_topic" not in p.stderr:
        fail("hz unknown topic: exit %d, %r" % (p.returncode, p.stderr))
    for args in (["topic"], ["topic", "sideways"], ["topic", "list", "--bogus"], ["topic", "list", "--wait", "x"],
                 ["topic", "echo"], ["topic", "echo", "a", "b"], ["topic", "echo", "a", "--count", "0"],
                 ["topic", "hz", "a", "--window", "-3"], ["topic", "list", "--domain", "500"],
                 ["describe", "--json", "--markdown"], ["describe", "--plugin", "no_such_plugin"], ["describe", "x"],
                 ["describe", "--plugin", "singularis_components", "no_such_type"], ["list-controllers"],
                 ["switch", "--list", "--domain", DOMAIN], ["list-controllers", "--deployment", "no_such.xml"]):
        p = run(args, check=False)
        if p.returncode != 2 or "error" not in p.stderr:
            fail("%s: exit %d, %r (expected 2)" % (args, p.returncode, p.stderr))
    print("errors: unknown topic exit 1, bad options exit 2")


{"describe": mode_describe, "list": mode_list, "echo": mode_echo, "hz": mode_hz, "controllers": mode_controllers,
 "errors": mode_errors}[MODE]()
