#!/usr/bin/env python3
"""Recordings that Foxglove shows fully, and singularis info, end to end.

  test_foxglove.py EXE DEPLOY_DIR CHECK_MJS MODE DOMAIN

Every file is read back by the Node MCAP reader of tools/mcap-check (@mcap/core +
@foxglove/omgidl-serialization), a decoder nobody here wrote; robot facts come from the URDF file
itself (Python's XML parser), counts from the recorder's own table.

Modes:
  robot    deploy --record of the wrist crossing (1 s): the file holds the URDF as attachment
           robot.urdf (application/xml) and as the one /robot_description message, both the URDF
           file's bytes (schema std_msgs/msg/String); /joint_states (sensor_msgs/msg/JointState,
           ros2msg) has the URDF's movable joint names in order and, message by message, the
           positions, velocities and efforts (the applied torques) of the raw joint_state channel,
           stamped with its log time; /tf (tf2_msgs/msg/TFMessage) has one message per joint
           state, and every 50th equals the URDF's joint transforms at those positions computed
           from the XML (tests/support/urdf_frames.py), to 1e-9.
  simtime  deploy --record --log-time sim: every joint_state (and /joint_states) log time steps by
           the plant period (the scenario's dt) exactly, and info says "sim"; the default is
           "receive"; --log-time misuse is a usage error (exit 2) that leaves no file.
  info     singularis info --json of a recording: messages, per-topic counts, attachments, chunks,
           start and end equal the Node reader's; lost per topic equals the recorder's table; the
           deployment is named; the text form lists every topic. The file cut short: exit 1, one
           line saying truncated and naming record --recover.
  badinput info of a missing file, of a file that is not MCAP, without a file: one line, exit 2.
"""
import json
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from mcap_node import node_decode as node_reader, recorder_table  # noqa: E402
from urdf_frames import UrdfFrames, tf_errors  # noqa: E402

exe, deploy_dir, check_mjs, mode, domain = sys.argv[1:6]
deploy_dir = os.path.abspath(deploy_dir)
cli = CliCheck(exe, "info", "foxglove." + mode)
check = cli.check
DEPLOYMENT = os.path.join(deploy_dir, "wrist-crossing.xml")
URDF = os.path.join(deploy_dir, "robots", "puma560.urdf")


def run(*args, timeout=300):
    return subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout)


def record(path, *extra):
    r = run("deploy", DEPLOYMENT, "--domain", domain, "--duration", "1", "--record", path, *extra)
    check(r.returncode == 0, "deploy --record %s failed: %s" % (" ".join(extra), r.stderr[-2000:]))
    return r


def node_decode(path):
    messages, summary = node_reader(check, check_mjs, path)
    return messages or [], summary


def by_topic(messages):
    out = {}
    for m in messages:
        out.setdefault(m["topic"], []).append(m)
    return out


def stamp_ns(header):
    return int(header["stamp"]["sec"]) * 1000000000 + int(header["stamp"]["nanosec"])


with tempfile.TemporaryDirectory() as tmp:
    rec = os.path.join(tmp, "run.mcap")
    if mode == "robot":
        record(rec, "--quiet")
        messages, summary = node_decode(rec)
        urdf_text = open(URDF, encoding="utf-8").read()
        if summary is not None:
            atts = summary["attachments"]
            check(atts == [{"name": "robot.urdf", "mediaType": "application/xml", "size": len(urdf_text.encode())}],
                  "attachments: %s" % atts)
            t = by_topic(messages)
            desc = t.get("/robot_description", [])
            check(len(desc) == 1 and desc[0]["schema"] == "std_msgs/msg/String"
                  and desc[0]["message"]["data"] == urdf_text, "/robot_description: %d messages" % len(desc))
            movable = [j.get("name") for j in ET.parse(URDF).getroot().findall("joint") if j.get("type") != "fixed"]
            raw = {m["logTime"]: m["message"] for m in t.get("joint_state", [])}
            js = t.get("/joint_states", [])
            check(len(js) == len(raw) and len(js) > 900, "/joint_states %d messages, joint_state %d" % (len(js), len(raw)))
            bad = 0
            for m in js:
                msg, r = m["message"], raw.get(m["logTime"])
                ok = (m["schema"] == "sensor_msgs/msg/JointState" and msg["name"] == movable and r is not None
                      and msg["position"] == r["q"][:r["dof"]] and msg["velocity"] == r["qd"][:r["dof"]]
                      and msg["effort"] == r["tau_applied"][:r["dof"]]
                      and stamp_ns(msg["header"]) == int(m["logTime"]))
                bad += 0 if ok else 1
            check(bad == 0, "%d /joint_states messages differ from joint_state (names %s)" % (bad, movable))
            tf = t.get("/tf", [])
            links = [j.find("child").get("link") for j in ET.parse(URDF).getroot().findall("joint")]
            check(len(tf) == len(js) and all(
                sorted(x["child_frame_id"] for x in m["message"]["transforms"]) == sorted(links) for m in tf),
                  "/tf: %d messages, children %s, URDF joints' children %s"
                  % (len(tf), [x["child_frame_id"] for x in tf[0]["message"]["transforms"]] if tf else None, links))
            # Every 50th /tf against the URDF's joints at the /joint_states positions of the same
            # log time, computed from the XML (tests/support/urdf_frames.py).
            frames = UrdfFrames(URDF)
            js_at = {m["logTime"]: dict(zip(m["message"]["name"], m["message"]["position"])) for m in js}
            worst_p = worst_r = 0.0
            parents = []
            for m in tf[::50]:
                check(m["schema"] == "tf2_msgs/msg/TFMessage", "/tf schema %s" % m["schema"])
                e_p, e_r, wrong = tf_errors(frames, m["message"], js_at.get(m["logTime"], {}))
                worst_p, worst_r = max(worst_p, e_p), max(worst_r, e_r)
                parents += wrong
            check(worst_p < 1e-9 and worst_r < 1e-9 and not parents,
                  "/tf differs from the URDF at the joint positions: %.3g m, %.3g (rotation), parents %s"
                  % (worst_p, worst_r, parents[:3]))
        check(not os.path.exists(os.path.join(tmp, "run.mcap.tmp")), "left a temporary file")

    elif mode == "simtime":
        dt = float(ET.parse(os.path.join(deploy_dir, "scenarios", "wrist-crossing.xml")).getroot()
                   .find("plant").get("dt"))
        period = round(dt * 1e9)
        record(rec, "--quiet", "--log-time", "sim")
        messages, summary = node_decode(rec)
        t = by_topic(messages)
        for topic in ("joint_state", "/joint_states"):
            times = [int(m["logTime"]) for m in t.get(topic, [])]
            steps = {b - a for a, b in zip(times, times[1:])}
            check(len(times) > 900 and steps == {period}, "%s: %d log times, steps %s (expected %d ns)"
                  % (topic, len(times), sorted(steps)[:5], period))
            stamps = [int(m["message"]["stamp"]["cycle"]) for m in t.get("joint_state", [])]
            check(times and times[0] + (stamps[-1] - stamps[0]) * period == times[-1], "%s: first/last" % topic)
        r = run("info", rec, "--json")
        check(r.returncode == 0 and json.loads(r.stdout)["log_time"] == "sim", "info log_time: %s" % r.stdout[:300])
        if r.returncode == 0:
            rates = [t["rate_hz"] for t in json.loads(r.stdout)["topics"] if t["topic"] == "joint_state"]
            check(len(rates) == 1 and abs(rates[0] - 1.0 / dt) < 1e-6, "info rate of joint_state: %s" % rates)
        wall = os.path.join(tmp, "wall.mcap")
        record(wall, "--quiet")
        r = run("info", wall, "--json")
        check(r.returncode == 0 and json.loads(r.stdout)["log_time"] == "receive", "default log_time: %s" % r.stdout[:300])
        for args, what in (
                (["deploy", DEPLOYMENT, "--log-time", "sim"], "an option of --record"),
                (["deploy", DEPLOYMENT, "--domain", domain, "--record", os.path.join(tmp, "x.mcap"), "--log-time", "wall"],
                 "log-time"),
                (["deploy", os.path.join(deploy_dir, "wrist-crossing-realtime.xml"), "--domain", domain, "--record",
                  os.path.join(tmp, "x.mcap"), "--log-time", "sim", "--duration", "1"], "realtime"),
                (["record", "-o", os.path.join(tmp, "x.mcap"), "--log-time", "sim", "--domain", domain],
                 "needs --deployment")):
            r = run(*args, timeout=120)
            check(r.returncode == 2 and what in r.stderr and len(r.stderr.strip().splitlines()) == 1,
                  "%s: exit %d %r" % (" ".join(args[:1] + args[-3:]), r.returncode, r.stderr[-600:]))
        check(not os.path.exists(os.path.join(tmp, "x.mcap")), "a refused run left x.mcap")

    elif mode == "info":
        d = record(rec)
        table = recorder_table(d.stdout)
        r = run("info", rec, "--json")
        check(r.returncode == 0, "info --json: %s" % r.stderr)
        messages, summary = node_decode(rec)
        if r.returncode == 0 and summary is not None:
            info = json.loads(r.stdout)
            times = [int(m["logTime"]) for m in messages]
            check(info["messages"] == summary["messages"] == len(messages), "messages %s vs %s" % (info["messages"], summary["messages"]))
            check({t["topic"]: t["count"] for t in info["topics"]} == summary["perTopic"],
                  "per-topic counts: %s vs %s" % (info["topics"], summary["perTopic"]))
            check(info["start_ns"] == min(times) and info["end_ns"] == max(times), "start/end")
            check(sum(info["compression"].values()) == summary["chunks"] and "zstd" in info["compression"],
                  "chunks %s vs %d" % (info["compression"], summary["chunks"]))
            check([{"name": a["name"], "mediaType": a["media_type"], "size": a["size"]} for a in info["attachments"]]
                  == summary["attachments"], "attachments %s vs %s" % (info["attachments"], summary["attachments"]))
            check(len(table) >= 6 and all(
                any(t["topic"] == k and t["count"] == n and t["lost"] == lost for t in info["topics"])
                for k, (n, lost) in table.items()), "recorder table %s vs info %s" % (table, info["topics"]))
            check(info["lost_total"] == sum(lost for _, lost in table.values()), "lost_total")
            check(info["deployment"]["name"] == "wrist-crossing" and info["deployment"]["time_mode"] == "lockstep",
                  "deployment: %s" % info["deployment"])
            for t in info["topics"]:
                if t["count"] > 100:  # a 1 kHz loop topic: rate from the file's own times
                    check(t["rate_hz"] is not None and t["rate_hz"] > 0, "rate of %s" % t["topic"])
        r = run("info", rec)
        check(r.returncode == 0 and all(("Topic: %s |" % k) in r.stdout for k in table)
              and "robot.urdf | application/xml" in r.stdout and "Deployment:         wrist-crossing" in r.stdout,
              "info text: %r" % r.stdout[-1500:])
        data = open(rec, "rb").read()
        cut = os.path.join(tmp, "cut.mcap")
        open(cut, "wb").write(data[: len(data) // 2])
        r = run("info", cut)
        check(r.returncode == 1 and r.stdout == "" and "truncated" in r.stderr and "record --recover" in r.stderr
              and len(r.stderr.strip().splitlines()) == 1, "cut file: exit %d %r" % (r.returncode, r.stderr))

    elif mode == "badinput":
        missing = os.path.join(tmp, "nothing.mcap")
        r = run("info", missing)
        check(r.returncode == 2 and missing in r.stderr and "no such file" in r.stderr, "missing: %r" % r.stderr)
        notmcap = os.path.join(tmp, "not.mcap")
        open(notmcap, "w").write("hello, this is not an MCAP file\n")
        r = run("info", notmcap)
        check(r.returncode == 2 and notmcap in r.stderr and "offset 0" in r.stderr
              and len(r.stderr.strip().splitlines()) == 1, "not MCAP: %r" % r.stderr)
        r = run("info")
        check(r.returncode == 2 and "expected one recording" in r.stderr, "no file: %r" % r.stderr)
        r = run("info", notmcap, "--bogus")
        check(r.returncode == 2 and "bogus" in r.stderr, "unknown option: %r" % r.stderr)
    else:
        check(False, "unknown mode " + mode)

cli.finish()
