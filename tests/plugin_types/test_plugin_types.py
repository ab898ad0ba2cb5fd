#!/usr/bin/env python3
"""A plugin's own topic type, recorded, replayed and decoded, end to end.

  test_plugin_types.py EXE TEST_DIR PLUGIN_DIR CHECK_MJS DOMAIN

The test plugin singularis_test_probe (probe_plugin.cpp) brings ProbeSample (Probe.idl), a type
the framework and the recorder know nothing of:
  1. `deploy probe.xml --record`: the recorder gets the type from the deployment's <plugin>; the
     file's channel has the type's self-contained IDL as its omgidl schema, and the Foxglove
     decoder (tools/mcap-check) decodes all 100 samples with the values the plugin wrote (the
     formulas of Probe.idl, computed here).
  2. `replay` of that file (no plugin: a raw writer under the recorded type name) into
     probe-check.xml, whose probe_check reads the plugin's generated type and fails at the first
     sample that differs from the formulas: it must finish with 100 correct samples. The replay
     is recorded at the same time by a standalone `record --plugin singularis_test_probe`, whose
     file decodes to the same messages, and by a standalone recorder without --plugin, which
     learns the type from the description the replayer writes on singularis/types (the file's
     schema): its file decodes to the same messages too.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402

exe, test_dir, plugin_dir, check_mjs, domain = sys.argv[1:6]
domain = int(domain)
cli = CliCheck(exe, "deploy", "plugin_types")
check = cli.check
env = dict(os.environ, SINGULARIS_PLUGIN_PATH=plugin_dir)
N = 100


def run(*args, timeout=120):
    return subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout, env=env)


def start(*args):
    return subprocess.Popen([exe, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def node_decode(path):
    node = shutil.which("node")
    if node is None or not os.path.isdir(os.path.join(os.path.dirname(check_mjs), "node_modules")):
        check(False, "node or tools/mcap-check/node_modules missing: run tools/setup.sh")
        return []
    r = subprocess.run([node, check_mjs, path], capture_output=True, text=True, timeout=120)
    check(r.returncode == 0, "the Node MCAP reader failed on %s: %s" % (path, r.stderr[-1500:]))
    return [j for j in map(json.loads, r.stdout.splitlines()) if "summary" not in j] if r.returncode == 0 else []


def expected(k):
    # Probe.idl's formulas, written out independently of probe_plugin.cpp.
    return {"value": 0.5 * k + 0.125, "counter": str(3 * k + 1), "vec": [float(k), float(-k), k * k / 4.0],
            "label": "probe", "odd": k % 2 == 1}


def check_probe_messages(messages, what):
    probe = [m for m in messages if m["topic"] == "probe"]
    check(len(probe) == N, "%s: %d probe messages, expected %d" % (what, len(probe), N))
    cycles = []
    for m in probe:
        check(m["schema"] == "singularis_test::ProbeSample", "%s: schema %r" % (what, m["schema"]))
        msg = m["message"]
        k = int(msg["stamp"]["cycle"])
        cycles.append(k)
        got = {key: msg[key] for key in ("value", "counter", "vec", "label", "odd")}
        got["counter"] = str(got["counter"])
        if got != expected(k):
            check(False, "%s: the sample of cycle %d decodes as %r, the plugin wrote %r" % (what, k, got, expected(k)))
            break
    check(cycles == sorted(set(cycles)), "%s: cycles not strictly increasing: %s" % (what, cycles[:10]))
    return probe


tmp = tempfile.mkdtemp(prefix="singularis-plugin-types-")
try:
    # 1. deploy --record: the type from the deployment's plugin.
    rec = os.path.join(tmp, "probe.mcap")
    r = run("deploy", os.path.join(test_dir, "probe.xml"), "--domain", str(domain), "--record", rec, "--quiet")
    check(r.returncode == 0, "deploy --record of probe.xml failed: %s %s" % (r.stdout[-800:], r.stderr[-1500:]))
    check("not recorded" not in r.stdout + r.stderr, "the recorder refused a topic: %s" % (r.stdout + r.stderr))
    recorded = check_probe_messages(node_decode(rec), "deploy --record")

    # 2. replay into the checking deployment (no plugin for the replayer), recorded again by a
    # standalone recorder that knows the type from --plugin, and by one that does not know it.
    rec2 = os.path.join(tmp, "replayed.mcap")
    rec3 = os.path.join(tmp, "unknown.mcap")
    ready2, ready3 = os.path.join(tmp, "ready2"), os.path.join(tmp, "ready3")
    rec_plugin = start("record", "-o", rec2, "--topics", "probe", "--domain", str(domain + 1), "--plugin",
                       "singularis_test_probe", "--ready-file", ready2, "--quiet")
    rec_bare = start("record", "-o", rec3, "--topics", "probe", "--domain", str(domain + 1), "--ready-file", ready3,
                     "--quiet")
    deadline = time.time() + 30
    while not (os.path.exists(ready2) and os.path.exists(ready3)) and time.time() < deadline:
        time.sleep(0.05)
    checker = start("deploy", os.path.join(test_dir, "probe-check.xml"), "--domain", str(domain + 1))
    # Three readers: the checker and the two recorders.
    r = run("replay", rec, "--topics", "probe", "--rate", "2", "--domain", str(domain + 1), "--wait-for-readers", "3",
            "--wait-timeout", "30")
    check(r.returncode == 0 and "%d messages replayed" % N in r.stdout, "replay: %r %r" % (r.stdout, r.stderr))
    try:
        out, err = checker.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        checker.kill()
        out, err = checker.communicate()
        check(False, "probe_check did not finish: it did not get %d correct samples: %s" % (N, err[-1500:]))
    check(checker.returncode == 0, "probe_check failed (a replayed sample did not decode to the plugin's values): "
          "%s %s" % (out[-800:], err[-1500:]))
    time.sleep(1.0)
    outs = {}
    for name, p in (("record --plugin", rec_plugin), ("record", rec_bare)):
        p.send_signal(2)
        outs[name] = p.communicate(timeout=60)
        check(p.returncode == 0, "%s failed: %s" % (name, outs[name][1][-1500:]))
    again = check_probe_messages(node_decode(rec2), "record --plugin of the replay")
    check([m["message"] for m in again] == [m["message"] for m in recorded],
          "the replayed samples differ from the recorded ones")
    learned = check_probe_messages(node_decode(rec3), "record without the plugin (the type learned)")
    check([m["message"] for m in learned] == [m["message"] for m in recorded],
          "the samples recorded with the learned type differ from the recorded ones")

    # Bad input: a --plugin that is not there.
    r = run("record", "-o", os.path.join(tmp, "x.mcap"), "--plugin", "no_such_plugin")
    check(r.returncode == 2 and "--plugin: plugin 'no_such_plugin' not found" in r.stderr, "missing plugin: %r" % r.stderr)
    check(not os.path.exists(os.path.join(tmp, "x.mcap")), "a failed record left its output file")
finally:
    shutil.rmtree(tmp, ignore_errors=True)
cli.finish()
