#!/usr/bin/env python3
"""Recording DDS traffic to MCAP, end to end.

  test_record_cli.py EXE DEPLOY_DIR TEST_DIR CHECK_MJS MODE DOMAIN

Modes:
  lockstep  deploy --record of the wrist crossing (one process): every sample of every loop topic
            recorded (cycles 0..6500, nothing lost); singularis analyze of the file gives the live
            run's metrics JSON exactly; a reader nobody here wrote (@mcap/core +
            @foxglove/omgidl-serialization, tools/mcap-check) parses every schema and decodes every
            message, and the values it decodes equal those decoded by the generated C++ types
            (analyze's CSV) and the cycle stamps run 0..6500 on every loop topic.
  split     the same for the three-process deployment.
  realtime  deploy --record of the realtime wrist crossing for 3 s: every state the plant wrote is
            either in the file or counted as lost (loss is never silent), and loss is below 0.5 %.
  recover   a standalone recorder killed with SIGKILL mid-run: the file is readable up to its last
            complete chunk; record --recover rewrites it with a summary that the Node reader indexes.
  replay    the recorded joint_state replayed into kinematics + region detector
            (tests/record/replay-detector.xml): the region states they publish are the recorded ones.
  badinput  not MCAP, truncated, a bad CRC, an unknown topic: clear messages with offsets.
"""
import csv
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
from mcap_node import node_decode as node_reader, recorder_table as counts_of  # noqa: E402
from run_checks import copy_of  # noqa: E402

exe, deploy_dir, test_dir, check_mjs, mode, domain = sys.argv[1:7]
deploy_dir, test_dir = os.path.abspath(deploy_dir), os.path.abspath(test_dir)
domain = int(domain)
cli = CliCheck(exe, "deploy", "record." + mode)
check = cli.check
LOOP = ["joint_state", "joint_state_truth", "model_state", "region_state", "task_reference", "torque"]


def run(*args, timeout=300):
    return subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout)


def node_decode(path):
    return node_reader(check, check_mjs, path)


def check_recording(path, metrics_json, tmp, expect_cycles):
    """analyze == live metrics; the Node reader decodes everything, with the C++ values."""
    a_json, a_csv = os.path.join(tmp, "analyze.json"), os.path.join(tmp, "analyze.csv")
    r = run("analyze", path, "--json", a_json, "--csv", a_csv)
    check(r.returncode == 0, "analyze failed: %s" % r.stderr)
    if r.returncode != 0:
        return
    live, offline = json.load(open(metrics_json)), json.load(open(a_json))
    check(live == offline, "analyze of the recording differs from the live metrics:\n%s\n%s" % (offline, live))
    messages, summary = node_decode(path)
    if messages is None:
        return
    check(summary is not None and summary.get("indexed"), "the Node reader found no summary/index: %s" % summary)
    by_topic = {}
    for m in messages:
        by_topic.setdefault(m["topic"], []).append(m)
    for t in LOOP:
        cycles = sorted(int(m["message"]["stamp"]["cycle"]) for m in by_topic.get(t, []))
        check(cycles == list(range(expect_cycles)), "%s: cycles recorded %d (expected 0..%d, each once)"
              % (t, len(cycles), expect_cycles - 1))
    # Values: Node's decoding of joint_state_truth and torque against the generated C++ types'.
    rows = list(csv.DictReader(open(a_csv)))
    truth = {int(m["message"]["stamp"]["cycle"]): m["message"] for m in by_topic.get("joint_state_truth", [])}
    torque = {int(m["message"]["stamp"]["cycle"]): m["message"] for m in by_topic.get("torque", [])}
    bad = 0
    for k, row in enumerate(rows):
        for i in range(6):
            for node_value, csv_value in ((truth[k]["q"][i], row["q%d" % (i + 1)]),
                                          (truth[k]["qd"][i], row["qd%d" % (i + 1)]),
                                          (torque[k]["tau"][i], row["tau%d" % (i + 1)])):
                if abs(node_value - float(csv_value)) > 1e-9 * max(1.0, abs(node_value)):
                    bad += 1
    check(len(rows) == expect_cycles - 1, "analyze CSV has %d rows" % len(rows))
    check(bad == 0, "%d decoded values differ between the Node reader and the C++ types" % bad)
    check(all(m["message"]["source"] == "controller" for m in by_topic.get("torque", [])), "torque source names")


with tempfile.TemporaryDirectory() as tmp:
    if mode in ("lockstep", "split", "ur5e"):
        # ur5e: the second arm (UR5e, generic singularity model), 5.5 s.
        name = {"lockstep": "wrist-crossing", "split": "wrist-crossing-split", "ur5e": "ur5e-wrist-crossing"}[mode]
        cycles = 5501 if mode == "ur5e" else 6501
        f = os.path.join(deploy_dir, name + ".xml")
        rec, met = os.path.join(tmp, "run.mcap"), os.path.join(tmp, "metrics.json")
        r = run("deploy", f, "--domain", str(domain), "--record", rec, "--metrics", met)
        check(r.returncode == 0, "deploy --record failed: %s" % r.stderr[-2000:])
        if r.returncode == 0:
            c = counts_of(r.stdout)
            for t in LOOP:
                check(c.get(t) == (cycles, 0), "%s: recorded (messages, lost) = %s, expected (%d, 0)" % (t, c.get(t), cycles))
            check(str(6 * cycles) in r.stdout or " 0 lost" in r.stdout, "no total line: %r" % r.stdout[-500:])
            check_recording(rec, met, tmp, cycles)
        if r.returncode == 0 and mode != "ur5e":
            # The plotting tool draws from the recording (through singularis analyze).
            plot = os.path.join(os.path.dirname(check_mjs), "..", "plot_figures.py")
            figs = os.path.join(tmp, "figs")
            p = subprocess.run(["python3", plot, "--recording", rec, "--bin", exe, "--out", figs],
                               capture_output=True, text=True, timeout=300)
            png = os.path.join(figs, "torque-at-exit-wrist-crossing.png")
            check(p.returncode == 0 and os.path.isfile(png) and os.path.getsize(png) > 10000,
                  "plot_figures --recording: %d %r" % (p.returncode, p.stderr[-800:]))

    elif mode == "realtime":
        # (without its overload budget: a timing figure, measured by bench/deploy/load_figure.py)
        f = copy_of(os.path.join(deploy_dir, "wrist-crossing-realtime.xml"), deploy_dir, tmp, budgets=False)
        rec = os.path.join(tmp, "rt.mcap")
        r = run("deploy", f, "--domain", str(domain), "--record", rec, "--duration", "3")
        check(r.returncode == 0, "realtime deploy --record failed: %s" % r.stderr[-2000:])
        c = counts_of(r.stdout)
        steps = re.search(r"plant: steps (\d+),", r.stderr)
        check(steps is not None, "no plant counters in %r" % r.stderr[-1500:])
        if steps and "joint_state" in c:
            written = int(steps.group(1)) + 1  # the state of cycle 0 and one per step
            got, lost = c["joint_state"]
            # Samples written before the recorder matched cannot exist (it matched before cycle 0),
            # so every state is in the file or counted as lost.
            check(got + lost == written, "joint_state: %d recorded + %d lost != %d written" % (got, lost, written))
            check(lost <= 0.005 * written, "joint_state: %d of %d lost" % (lost, written))
            print("realtime: %d states written, %d recorded, %d lost" % (written, got, lost))
        r = run("analyze", rec)
        check(r.returncode == 0, "analyze of the realtime recording failed: %s" % r.stderr)

    elif mode == "recover":
        rec = os.path.join(tmp, "killed.mcap")
        # (standalone: the robot types come from the robot plugin, named with --plugin)
        recorder = subprocess.Popen([exe, "record", "-o", rec, "--all", "--domain", str(domain), "--chunk-size", "64",
                                     "--plugin", "singularis_components"],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(1.0)
        dep = subprocess.Popen([exe, "deploy", os.path.join(deploy_dir, "wrist-crossing-realtime.xml"), "--domain",
                                str(domain), "--duration", "4", "--quiet"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        time.sleep(4.0)
        recorder.kill()
        recorder.wait()
        dep.communicate(timeout=60)
        size = os.path.getsize(rec)
        # (a standalone recorder does not know the deployment: say what ran)
        r = run("analyze", rec, "--scenario", "wrist-crossing", "--controller", "paper")
        check(re.search(r"offset \d+|cut|incomplete|truncat|no Footer|DataEnd", r.stderr, re.I) is not None,
              "a killed recording should be reported as cut: %r" % r.stderr)
        check(r.returncode == 0, "analyze of the killed recording failed: %s" % r.stderr)
        r = run("record", "--recover", rec)
        check(r.returncode == 0 and "rewritten with a summary" in r.stdout, "recover: %r %r" % (r.stdout, r.stderr))
        m = re.search(r"(\d+) messages", r.stdout)
        check(m is not None and int(m.group(1)) > 1000, "recover kept too few messages: %r" % r.stdout)
        messages, summary = node_decode(rec)
        if summary is not None:
            check(summary.get("indexed") and summary["messages"] == int(m.group(1)),
                  "the recovered file: %s (size before %d)" % (summary, size))

    elif mode == "replay":
        rec = os.path.join(tmp, "orig.mcap")
        r = run("deploy", os.path.join(deploy_dir, "wrist-crossing.xml"), "--domain", str(domain), "--record", rec)
        check(r.returncode == 0, "recording the run failed: %s" % r.stderr[-1500:])
        rec2 = os.path.join(tmp, "replayed.mcap")
        det = subprocess.Popen([exe, "deploy", os.path.join(test_dir, "replay-detector.xml"), "--domain",
                                str(domain + 1), "--record", rec2, "--quiet"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        r = run("replay", rec, "--topics", "joint_state", "--rate", "4", "--domain", str(domain + 1),
                "--wait-for-readers", "2", "--wait-timeout", "30")
        check(r.returncode == 0 and "6501 messages replayed" in r.stdout, "replay: %r %r" % (r.stdout, r.stderr))
        # Every replayed sample is in kinematics' reader (the replay waited for the acknowledgements);
        # give the detector and the second recorder time to finish the tail, then stop (Ctrl-C stops
        # promptly, without waiting for cycles in flight).
        time.sleep(3.0)
        det.send_signal(signal.SIGINT)
        out, err = det.communicate(timeout=60)
        check(det.returncode == 0, "the replayed deployment: %s" % err[-1500:])
        a, _ = node_decode(rec)
        b, _ = node_decode(rec2)
        if a is not None and b is not None:
            orig = {int(m["message"]["stamp"]["cycle"]): m["message"] for m in a if m["topic"] == "region_state"}
            again = {int(m["message"]["stamp"]["cycle"]): m["message"] for m in b if m["topic"] == "region_state"}
            # Every region state the detector published is the recorded one, bit for bit in value.
            diff = [k for k in again if again[k] != orig.get(k)]
            check(not diff, "%d region states differ from the recorded ones (first: cycle %s)"
                  % (len(diff), diff[:1]))
            check(len(again) == 6501, "the replayed detector published %d of 6501 region states" % len(again))
            active = sum(1 for m in orig.values() if any(r["active"] for r in m["regions"][: m["count"]]))
            check(active > 0, "the recording never entered a region: not a meaningful comparison")

    elif mode == "badinput":
        notmcap = os.path.join(tmp, "not.mcap")
        open(notmcap, "w").write("hello, this is not an MCAP file\n")
        r = run("analyze", notmcap)
        check(r.returncode == 2 and "offset 0" in r.stderr and notmcap in r.stderr, "not MCAP: %r" % r.stderr)
        r = run("replay", notmcap)
        check(r.returncode == 2 and "offset 0" in r.stderr, "replay of not MCAP: %r" % r.stderr)
        # A good small recording to damage.
        rec = os.path.join(tmp, "good.mcap")
        r = run("deploy", os.path.join(deploy_dir, "wrist-crossing.xml"), "--domain", str(domain), "--record", rec,
                "--duration", "1", "--quiet")
        check(r.returncode == 0, "recording failed: %s" % r.stderr[-1500:])
        data = open(rec, "rb").read()
        cut = os.path.join(tmp, "cut.mcap")
        open(cut, "wb").write(data[: len(data) * 2 // 3])
        r = run("analyze", cut, "--scenario", "wrist-crossing", "--controller", "paper")
        check(r.returncode == 0 and re.search(r"offset \d+", r.stderr), "truncated: %r" % r.stderr)
        bad = os.path.join(tmp, "badcrc.mcap")
        b = bytearray(data)
        b[len(b) // 3] ^= 0xFF  # inside a chunk
        open(bad, "wb").write(bytes(b))
        r = run("analyze", bad)
        check(r.returncode == 2 and re.search(r"offset \d+", r.stderr) and re.search(r"crc|compress", r.stderr, re.I),
              "bad CRC: %r" % r.stderr)
        r = run("replay", rec, "--topics", "nosuch", "--domain", str(domain))
        check(r.returncode == 2 and "no topic 'nosuch'" in r.stderr, "unknown topic: %r" % r.stderr)
        r = run("record", "-o", os.path.join(tmp, "x.mcap"), "--topics", "a", "--all")
        check(r.returncode == 2 and "exclude" in r.stderr, "--topics with --all: %r" % r.stderr)
        r = run("record", "--recover", notmcap)
        check(r.returncode == 2 and "offset 0" in r.stderr, "recover of not MCAP: %r" % r.stderr)
    else:
        sys.exit("unknown mode " + mode)
cli.finish()
