#!/usr/bin/env python3
"""Tools that see every topic on their own: the types a deployment describes on singularis/types.

  test_wire_types.py EXE SOURCE_DIR PROBE_PLUGIN_DIR FOREIGN_COMMANDER PLAIN_READER MODE DOMAIN

learn  tests/plugin_types/probe.xml (ProbeSample, a type only the test plugin knows) runs with its
       plugin; a standalone `record --all` and `topic echo probe`, both without the plugin (no
       SINGULARIS_PLUGIN_PATH, no --plugin), started before it: the file's probe channel has as
       schema exactly the text built here from the IDL files in tests/plugin_types and idl/
       (Common.idl, then Probe.idl, preprocessor lines removed), the Foxglove decoder
       (tools/mcap-check) decodes all 100 samples (the deployment waits for the two tools'
       readers: deploy --extra-readers 2) to Probe.idl's formulas, and echo prints samples equal
       to the formulas.
raw    a plain Fast DDS program (tests/robot/foreign_commander) writes JointTorqueCommand on
       `torque` and describes no type: `record` without the plugin records it raw (a schemaless
       channel, every sample), warns and exits 1; `record --plugin singularis_components` records
       the same samples with the schema and exits 0; `topic echo torque` says in one line why it
       cannot decode it and exits 1.
late   a standalone recorder started after a lockstep run began (the run paused meanwhile): the samples written before are
       counted as lost and reported as "started late" with the first cycle recorded; the first
       cycle in the file (read by the Foxglove decoder) equals that count, and recorded + lost =
       every state written (the plant's steps + 1, from the deployment's own report). With deploy --extra-readers 1 and the recorder started first: from
       cycle 0, nothing lost.
pub    `topic pub` of a JointTorqueCommand (YAML, --stamp, 3 samples) is read by a plain Fast DDS
       reader with the generated type (tests/introspect/plain_torque_reader) and by `topic echo`
       without any plugin (the type from pub's own description); `topic info` names the reader's
       participant and QoS; values that do not fit, a non-finite number and a topic without
       readers are refused with one line.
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
from mcap_node import node_decode, recorder_table  # noqa: E402

exe, source, probe_dir, commander, plain_reader, mode, domain = sys.argv[1:8]
domain = int(domain)
cli = CliCheck(exe, "record", "introspect.wire_" + mode)
check = cli.check
check_mjs = os.path.join(source, "tools", "mcap-check", "check.mjs")
# Tools without any plugin: nothing on the plugin path but the framework's own directory.
bare = {k: v for k, v in os.environ.items() if k != "SINGULARIS_PLUGIN_PATH"}
with_probe = dict(bare, SINGULARIS_PLUGIN_PATH=probe_dir)


def start(*args, env=bare):
    return subprocess.Popen([exe, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def run(*args, env=bare, timeout=120):
    return subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout, env=env)


def stop(p, sig=signal.SIGINT, timeout=60):
    if p.poll() is None:
        p.send_signal(sig)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    return p.returncode, out, err


def wait_file(path, seconds=30):
    end = time.time() + seconds
    while not os.path.exists(path) and time.time() < end:
        time.sleep(0.05)
    return os.path.exists(path)


def file_text(path):
    t = open(path).read()
    # The C++ rule splits at '\n' and re-adds one per line: a file ending in '\n' gets no extra line.
    lines = t.split("\n")
    if t.endswith("\n"):
        lines = lines[:-1]
    return "".join(line + "\n" for line in lines if not line.lstrip(" \t").startswith("#"))


def expected_probe(k):
    # Probe.idl's formulas, written out independently of probe_plugin.cpp.
    return {"value": 0.5 * k + 0.125, "counter": 3 * k + 1, "vec": [float(k), float(-k), k * k / 4.0],
            "label": "probe", "odd": k % 2 == 1}


tmp = tempfile.mkdtemp(prefix="singularis-wire-")

if mode == "learn":
    out = os.path.join(tmp, "probe.mcap")
    ready = os.path.join(tmp, "ready")
    rec = start("record", "-o", out, "--all", "--domain", str(domain), "--ready-file", ready, "--quiet")
    echo = start("topic", "echo", "probe", "--count", "5", "--domain", str(domain), "--wait", "60")
    check(wait_file(ready), "the recorder did not start")
    time.sleep(1.0)
    # The deployment waits for the recorder's and echo's readers (--extra-readers 2): the recorder
    # then has every sample, whether its type was learned before the first one or after.
    dep = run("deploy", os.path.join(source, "tests", "plugin_types", "probe.xml"), "--domain", str(domain), "--quiet",
              "--extra-readers", "2", env=with_probe)
    check(dep.returncode == 0, "probe.xml: exit %d %s" % (dep.returncode, dep.stderr[-1500:]))
    try:
        eout, eerr = echo.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        echo.kill()
        eout, eerr = echo.communicate()
    erc = echo.returncode
    time.sleep(1.0)
    rrc, rout, rerr = stop(rec)
    check(rrc == 0, "record --all without the plugin: exit %d %s" % (rrc, rerr[-1500:]))
    check("without a schema" not in rerr, "a topic recorded raw: %s" % rerr[-1500:])
    table = recorder_table(rout, late=True)
    check("probe" in table, "no probe row in the recorder's table: %r" % rout)
    if "probe" in table:
        n, lost, late = table["probe"]
        check((n, lost, late) == (100, 0, 0), "probe: %d recorded, %d lost, %d late; expected all 100" % (n, lost, late))
    # The learned schema is the plugin's IDL, built here from the files.
    expected_idl = ("// ---- Common.idl ----\n" + file_text(os.path.join(source, "idl", "Common.idl")) + "\n" +
                    "// ---- Probe.idl ----\n" + file_text(os.path.join(source, "tests", "plugin_types", "Probe.idl")))
    lines = subprocess.run(["node", check_mjs, out, "--bytes"], capture_output=True, text=True, timeout=120)
    check(lines.returncode == 0, "the Foxglove decoder failed on the file: %s" % lines.stderr[-1500:])
    channels = [json.loads(l)["channel"] for l in lines.stdout.splitlines() if l.startswith('{"channel"')]
    probe_ch = [c for c in channels if c["topic"] == "probe"]
    check(len(probe_ch) == 1 and probe_ch[0]["schemaName"] == "singularis_test::ProbeSample",
          "the probe channel: %r" % channels)
    if probe_ch:
        check(probe_ch[0]["schema"] == expected_idl,
              "the learned schema differs from the IDL files:\n%s\n----\n%s" % (probe_ch[0]["schema"][:600], expected_idl[:600]))
    msgs, summary = node_decode(check, check_mjs, out)
    probe = [m for m in (msgs or []) if m["topic"] == "probe"]
    check(len(probe) == 100, "%d probe messages decoded" % len(probe))
    for m in probe:
        k = int(m["message"]["stamp"]["cycle"])
        got = {key: m["message"][key] for key in ("value", "counter", "vec", "label", "odd")}
        got["counter"] = int(got["counter"])
        if got != expected_probe(k):
            check(False, "cycle %d decodes as %r, the plugin wrote %r" % (k, got, expected_probe(k)))
            break
    # topic echo without the plugin.
    check(erc == 0, "topic echo probe without the plugin: exit %s %s" % (erc, eerr[-1000:]))
    samples = [json.loads(l) for l in eout.splitlines() if l.startswith("{")]
    check(len(samples) == 5, "topic echo printed %d samples: %r %r" % (len(samples), eout[-500:], eerr[-500:]))
    for s in samples:
        k = s["stamp"]["cycle"]
        got = {key: s[key] for key in ("value", "counter", "vec", "label", "odd")}
        check(got == expected_probe(k), "echo: cycle %d is %r, expected %r" % (k, got, expected_probe(k)))

elif mode == "raw":
    profiles = os.path.join(source, "deploy", "profiles", "singularis-qos.xml")
    raw_out, typed_out = os.path.join(tmp, "raw.mcap"), os.path.join(tmp, "typed.mcap")
    r1, r2 = os.path.join(tmp, "r1"), os.path.join(tmp, "r2")
    rec_raw = start("record", "-o", raw_out, "--topics", "torque", "--domain", str(domain), "--ready-file", r1, "--quiet")
    rec_typed = start("record", "-o", typed_out, "--topics", "torque", "--domain", str(domain), "--plugin",
                      "singularis_components", "--ready-file", r2, "--quiet")
    check(wait_file(r1) and wait_file(r2), "the recorders did not start")
    w = subprocess.Popen([commander, str(domain), profiles, "lockstep_command"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=bare)
    time.sleep(2.0)
    e = run("topic", "echo", "torque", "--count", "1", "--domain", str(domain), "--wait", "6")
    check(e.returncode == 1 and len(e.stderr.strip().splitlines()) == 1 and "cannot be decoded" in e.stderr
          and "singularis::msg::JointTorqueCommand" in e.stderr,
          "topic echo of an undescribed type: exit %d, %r" % (e.returncode, e.stderr))
    time.sleep(5.0)  # past the recorder's wait for the type (5 s)
    wrc, wout, werr = stop(w, signal.SIGTERM)
    written = [int(l.split()[1]) for l in wout.splitlines() if l.startswith("written ")]
    check(written and written[0] > 100, "the writer wrote %r: %s" % (written, werr[-500:]))
    time.sleep(1.0)
    rc, out, err = stop(rec_raw)
    check(rc == 1, "record of a type it cannot learn: exit %d, expected 1: %s" % (rc, err[-1000:]))
    check("torque" in err and "without a schema" in err and "recorded raw" in out + err,
          "no warning for the raw topic: %r %r" % (out[-800:], err[-800:]))
    rc2, out2, err2 = stop(rec_typed)
    check(rc2 == 0, "record --plugin singularis_components: exit %d %s" % (rc2, err2[-800:]))
    info = run("info", raw_out, "--json")
    check(info.returncode == 0, "info of the raw file: %d %s" % (info.returncode, info.stderr[-500:]))
    topics = {t["topic"]: t for t in json.loads(info.stdout)["topics"]} if info.returncode == 0 else {}
    t = topics.get("torque")
    raw_rows = recorder_table(out, late=True)
    check(t is not None and written and "torque" in raw_rows and t["count"] == raw_rows["torque"][0] and
          raw_rows["torque"][0] + raw_rows["torque"][1] == written[0],
          "raw file: torque %r, the recorder's table %r, %r written (recorded + lost = written)" % (t, raw_rows, written))
    check(t is not None and t["type"] == "singularis::msg::JointTorqueCommand", "the raw channel's type: %r" % (t,))
    check(t is not None and t.get("schema_encoding", "") in ("", None),
          "the raw channel has a schema: %r" % (t,))
    typed = {t["topic"]: t for t in json.loads(run("info", typed_out, "--json").stdout)["topics"]}
    typed_rows = recorder_table(out2, late=True)
    check(written and "torque" in typed_rows and typed.get("torque", {}).get("count") == typed_rows["torque"][0] and
          typed_rows["torque"][0] + typed_rows["torque"][1] == written[0],
          "typed file: %r, the recorder's table %r, %r written" % (typed.get("torque"), typed_rows, written))
    msgs, _ = node_decode(check, check_mjs, typed_out)
    check(msgs and all(m["message"]["tau"][0] == 40.0 for m in msgs if m["topic"] == "torque"),
          "the typed file's commands are not the writer's 40 N m")

elif mode == "late":
    wc = os.path.join(source, "deploy", "wrist-crossing.xml")
    # 1. The recorder joins a lockstep run that has begun.
    late_out = os.path.join(tmp, "late.mcap")
    # The process itself (--process: no supervisor), so that it can be paused: once its first
    # states are on the wire it is stopped (SIGSTOP) until the recorder runs, then continued. The
    # recorder is then certainly late, by the cycles run before the pause. The plant holds the arm
    # after the scenario (plant.duration) until the process is stopped; its report says how many
    # steps it made: one state per step, and the state of cycle 0.
    dep = start("deploy", wc, "--process", "main", "--set", "plant.duration=36000", "--domain", str(domain))
    e = run("topic", "echo", "joint_state", "--count", "1", "--domain", str(domain), "--wait", "60")
    check(e.returncode == 0, "the run did not start: %s" % e.stderr[-800:])
    dep.send_signal(signal.SIGSTOP)
    ready = os.path.join(tmp, "late.ready")
    rec = start("record", "-o", late_out, "--topics", "joint_state", "--domain", str(domain), "--ready-file", ready,
                "--quiet")
    check(wait_file(ready), "the recorder did not start")
    time.sleep(0.5)
    dep.send_signal(signal.SIGCONT)
    time.sleep(3.0)
    drc, dep_out, dep_err = stop(dep)
    check(drc == 0, "deploy, stopped by SIGINT: exit %d %s" % (drc, dep_err[-1000:]))
    steps = re.search(r"plant: steps (\d+)", dep_err)
    check(steps is not None, "no plant steps in the report: %s" % dep_err[-1500:])
    written = int(steps.group(1)) + 1 if steps else -1
    time.sleep(1.0)
    rc, out, err = stop(rec)
    check(rc == 0, "record: exit %d %s" % (rc, err[-800:]))
    table = recorder_table(out, late=True)
    n, lost, late = table.get("joint_state", (0, 0, 0))
    check(n + lost == written, "joint_state: %d recorded + %d lost != the %d states written (the plant's report)"
          % (n, lost, written))
    check(late > 0 and lost >= late, "a recorder that joined a running loop reported %d late, %d lost" % (late, lost))
    check("started late" in err and "joint_state" in err, "no 'started late' warning: %r" % err[-800:])
    msgs, _ = node_decode(check, check_mjs, late_out)
    cycles = [int(m["message"]["stamp"]["cycle"]) for m in (msgs or []) if m["topic"] == "joint_state"]
    check(cycles and min(cycles) == late and sorted(cycles) == list(range(late, late + len(cycles))),
          "the file has cycles %s..%s (%d), the recorder said %d were missed before it"
          % (min(cycles or [0]), max(cycles or [0]), len(cycles), late))
    check("first sample recorded is of cycle %d" % late in err, "the warning does not name the first cycle: %r" % err)
    # 2. Started first, with the deployment waiting for it: from cycle 0, nothing lost.
    first_out = os.path.join(tmp, "first.mcap")
    ready = os.path.join(tmp, "ready")
    # (--all: the deployment's writers wait for one reader each outside it, on every topic.)
    rec = start("record", "-o", first_out, "--all", "--domain", str(domain), "--ready-file", ready, "--quiet")
    check(wait_file(ready), "the recorder did not start")
    d = run("deploy", wc, "--duration", "1", "--domain", str(domain), "--extra-readers", "1", "--quiet", timeout=170)
    check(d.returncode == 0, "deploy --extra-readers 1: %d %s" % (d.returncode, d.stderr[-1000:]))
    time.sleep(1.0)
    rc, out, err = stop(rec)
    table = recorder_table(out, late=True)
    check(rc == 0 and table.get("joint_state") == (1001, 0, 0) and table.get("torque") == (1000, 0, 0),
          "recorder first, deploy --extra-readers 1: exit %d, %r %s" % (rc, table, err[-500:]))
    msgs, _ = node_decode(check, check_mjs, first_out)
    cycles = [int(m["message"]["stamp"]["cycle"]) for m in (msgs or []) if m["topic"] == "joint_state"]
    # (The reader lists messages by log time, the reception time: a repaired sample's comes late.)
    check(sorted(cycles) == list(range(1001)), "not every cycle from 0, once: %d cycles, %s ... %s"
          % (len(cycles), sorted(cycles)[:3], sorted(cycles)[-3:]))

elif mode == "pub":
    topic = "cmd_in"
    reader = subprocess.Popen([plain_reader, str(domain), topic, "3"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True)
    check(reader.stdout.readline().strip() == "ready", "the plain reader did not start")
    echo = start("topic", "echo", topic, "--count", "3", "--domain", str(domain), "--wait", "60")
    info = run("topic", "info", topic, "--domain", str(domain), "--json")
    check(info.returncode == 0, "topic info: %d %s" % (info.returncode, info.stderr))
    if info.returncode == 0:
        j = json.loads(info.stdout)
        check(j["types"][0]["name"] == "singularis::msg::JointTorqueCommand" and
              any(r["participant"] == "plain_torque_reader" and r["reliability"] == "RELIABLE" and
                  r["durability"] == "TRANSIENT_LOCAL" for r in j["readers"]),
              "topic info: %r" % j)
    value = "{stamp: {cycle: 7, time: 0.5}, dof: 6, tau: [1.5, -2, 3e-3, 4, 5, 6.25], source: pub-test, law: paper, " \
            "replan: {enabled: true, max_speed: 0.75}}"
    # The type from the reader's endpoint, its IDL text from the plugin.
    p = run("topic", "pub", topic, value, "--plugin", "singularis_components", "--count", "3", "--rate", "20", "--stamp",
            "--domain", str(domain), "--wait-for-readers", "2", "--wait", "30")
    check(p.returncode == 0 and "wrote 3 samples of singularis::msg::JointTorqueCommand" in p.stdout,
          "topic pub: %d %r %r" % (p.returncode, p.stdout, p.stderr))
    try:
        rout, rerr = reader.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        reader.kill()
        rout, rerr = reader.communicate()
    lines = [l.split() for l in rout.splitlines() if l.startswith("cycle ")]
    check(reader.returncode == 0 and len(lines) == 3, "the plain reader got %r" % rout)
    for k, l in enumerate(lines):
        tau = [float(x) for x in l[5:17]]
        check(int(l[1]) == 7 + k and l[3] == "6" and tau == [1.5, -2, 3e-3, 4, 5, 6.25] + [0.0] * 6 and
              l[18] == "pub-test" and l[20] == "paper" and l[22] == "1" and float(l[23]) == 0.75,
              "sample %d read by the generated type: %r" % (k, l))
    try:
        eout, eerr = echo.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        echo.kill()
        eout, eerr = echo.communicate()
    erc = echo.returncode
    samples = [json.loads(l) for l in eout.splitlines() if l.startswith("{")]
    check(erc == 0 and [s["stamp"]["cycle"] for s in samples] == [7, 8, 9] and
          all(s["tau"][:6] == [1.5, -2, 3e-3, 4, 5, 6.25] and s["source"] == "pub-test" for s in samples),
          "topic echo without the plugin: %d %r %r" % (erc, eout[-600:], eerr[-600:]))
    # Refusals: one line each, nothing written.
    for value, rc, words in (("{dofs: 6}", 2, "no member 'dofs'"), ("{tau: [.nan]}", 2, "finite"),
                             ("{dof: 70000}", 2, "out of range"), ("{dof: [1", 2, "not YAML or JSON")):
        r = run("topic", "pub", "nobody_reads", value, "--type", "JointTorqueCommand", "--plugin", "singularis_components",
                "--domain", str(domain), "--wait", "1")
        check(r.returncode == rc and words in r.stderr and len(r.stderr.strip().splitlines()) == 1,
              "topic pub %s: exit %d %r" % (value, r.returncode, r.stderr))
    r = run("topic", "pub", "nobody_reads", "{dof: 6}", "--type", "JointTorqueCommand", "--plugin", "singularis_components",
            "--domain", str(domain), "--wait", "1")
    check(r.returncode == 1 and "0 of 1 reader" in r.stderr, "topic pub without readers: %d %r" % (r.returncode, r.stderr))

else:
    check(False, "unknown mode " + mode)

cli.finish()
