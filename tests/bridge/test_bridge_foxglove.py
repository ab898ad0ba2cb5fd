#!/usr/bin/env python3
"""What Foxglove does with a live bridge besides subscribing, end to end, through Foxglove's own
client (@foxglove/ws-protocol's FoxgloveClient; tools/bridge-check/foxglove.mjs).

  test_bridge_foxglove.py EXE DEPLOY_DIR TOOLS_DIR DOMAIN

The lockstep controller swap (deploy/controller-swap-lockstep.xml, 20 simulated s) runs with
deploy --record beside a bridge started first with --deployment (so --log-time sim by default).
Checked:
  * serverInfo announces time, clientPublish and parameters, supportedEncodings json;
  * /robot_description (std_msgs/msg/String), /joint_states (sensor_msgs/msg/JointState), /tf
    (tf2_msgs/msg/TFMessage) are advertised with schemaEncoding ros2msg (the names Foxglove's 3D
    panel picks transforms, joint states and URDF topics by), their schemas parse with
    @foxglove/rosmsg and every message decodes with @foxglove/rosmsg2-serialization;
    /robot_description is the URDF file byte for byte;
  * the frames move and are the robot's: every 25th /tf against the URDF's joint transforms at the
    /joint_states positions of the same stamp, computed from the XML (tests/support/urdf_frames.py), and, composed from
    the base to the flange, against `singularis model --q Q --json`'s flange pose;
  * time: the server's time messages are epoch + simulated time (whole milliseconds of the plant's
    1 ms period), never go back, and every /joint_states frame is stamped and timed epoch + its
    sample's CycleStamp time;
  * parameters: getParameters gives the deployment's parameters (/paper/law = paper, ...) and the
    URDF as /robot_description; setParameters is refused with a status;
  * clientPublish: a switch to dls published by the client on singularis/switch/request (json) is
    answered "switched ... activated dls" and takes effect: in the recording of the same run (read
    by tools/mcap-check/topic.mjs, not through the bridge) the torque commands' source is paper before the
    reply's effective cycle and dls from it on; a switch to a controller that does not exist is
    answered with the deployment's refusal; a client channel on another topic is refused.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of  # noqa: E402
from urdf_frames import UrdfFrames, tf_errors, compose, norm, diff  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bridge_support as support  # noqa: E402

exe, deploy_dir, tools_dir, domain = sys.argv[1:5]
deploy_dir, tools_dir = os.path.abspath(deploy_dir), os.path.abspath(tools_dir)
cli = CliCheck(exe, "bridge", "bridge.foxglove")
check = cli.check
CLIENT = os.path.join(tools_dir, "bridge-check", "foxglove.mjs")
MCAP_TOPIC = os.path.join(tools_dir, "mcap-check", "topic.mjs")
URDF = os.path.join(deploy_dir, "robots", "puma560.urdf")
node = shutil.which("node")
if node is None or not os.path.isdir(os.path.join(tools_dir, "bridge-check", "node_modules")):
    check(False, "node or tools/bridge-check/node_modules missing: run tools/setup.sh")
    sys.exit(cli.finish())

tmp = tempfile.mkdtemp(prefix="bridge-foxglove-")
try:
    deploy_wall = 0.0
    dep = copy_of(os.path.join(deploy_dir, "controller-swap-lockstep.xml"), deploy_dir, tmp, budgets=False)
    ready, client_ready = os.path.join(tmp, "bridge.ready"), os.path.join(tmp, "client.ready")
    rec, got = os.path.join(tmp, "run.mcap"), os.path.join(tmp, "client.jsonl")
    bridge = subprocess.Popen([exe, "bridge", "--deployment", dep, "--domain", domain, "--port", "0",
                               "--ready-file", ready], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    client = None
    c_err = ""
    try:
        port = support.wait_file(check, ready, bridge, 60, "the bridge")
        if port is not None:
            client = subprocess.Popen([node, CLIENT, "ws://127.0.0.1:%s" % port, got, "--ready", client_ready,
                                       "--switch", "dls", "--switch", "no_such_controller", "--switch-after", "1500"],
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            if support.wait_file(check, client_ready, client, 60, "the Node client") is not None:
                t0 = time.monotonic()
                r = subprocess.run([exe, "deploy", dep, "--domain", domain, "--duration", "20", "--record", rec,
                                    "--quiet"], capture_output=True, text=True, timeout=300)
                deploy_wall = time.monotonic() - t0
                check(r.returncode == 0, "deploy failed (%d): %s" % (r.returncode, r.stderr[-1500:]))
    finally:
        b_out, b_err = support.stop(check, bridge, signal.SIGINT, 60)
        c_err = support.end_client(check, client)
    check(bridge.returncode == 0, "bridge exit %s: %s" % (bridge.returncode, b_err[-1500:]))
    check(client is not None and client.returncode == 0, "Node client: %s" % c_err[-1500:])

    events = [json.loads(l) for l in open(got)] if os.path.exists(got) else []
    info = next((e["serverInfo"] for e in events if "serverInfo" in e), {})
    caps = info.get("capabilities", [])
    check(all(c in caps for c in ("time", "clientPublish", "parameters")), "capabilities: %s" % caps)
    check(info.get("supportedEncodings") == ["json"], "supportedEncodings: %s" % info.get("supportedEncodings"))
    chans = {e["channel"]["topic"]: e["channel"] for e in events if "channel" in e}
    for topic, schema in (("/robot_description", "std_msgs/msg/String"), ("/joint_states", "sensor_msgs/msg/JointState"),
                          ("/tf", "tf2_msgs/msg/TFMessage")):
        c = chans.get(topic, {})
        check(c.get("schemaName") == schema and c.get("schemaEncoding") == "ros2msg" and c.get("encoding") == "cdr",
              "%s advertised as %s" % (topic, {k: c.get(k) for k in ("schemaName", "schemaEncoding", "encoding")}))
    msgs = {}
    for e in events:
        if "message" in e:
            msgs.setdefault(e["message"]["topic"], []).append(e["message"])
    desc = msgs.get("/robot_description", [])
    check(len(desc) == 1 and desc[0]["value"]["data"] == open(URDF, encoding="utf-8").read(),
          "/robot_description: %d messages, equal to the URDF: %s" % (len(desc), bool(desc) and desc[0]["value"]["data"][:40]))
    js, tf = msgs.get("/joint_states", []), msgs.get("/tf", [])
    check(len(js) > 1000 and len(tf) > 1000, "%d /joint_states and %d /tf messages" % (len(js), len(tf)))

    # Frames: against the URDF (tests/support/urdf_frames.py) and, composed, against singularis model.
    frames = UrdfFrames(URDF)
    js_at = {m["logTime"]: m["value"] for m in js}
    worst_p = worst_r = 0.0
    wrong, compared = [], 0
    for m in tf[::25]:
        j = js_at.get(m["logTime"])
        if j is None:
            continue
        compared += 1
        e_p, e_r, bad = tf_errors(frames, m["value"], dict(zip(j["name"], j["position"])))
        worst_p, worst_r = max(worst_p, e_p), max(worst_r, e_r)
        wrong += bad
    check(compared > 40 and worst_p < 1e-9 and worst_r < 1e-9 and not wrong,
          "/tf vs the URDF over %d messages: %.3g m, %.3g, wrong parents %s" % (compared, worst_p, worst_r, wrong[:3]))
    moved = max(max(m["value"]["position"][k] for m in js) - min(m["value"]["position"][k] for m in js)
                for k in range(len(js[0]["value"]["position"]))) if js else 0
    check(moved > 0.05, "the joints moved by at most %.3g rad over the run" % moved)
    children = {t["child_frame_id"] for t in tf[0]["value"]["transforms"]} if tf else set()
    parents = {t["header"]["frame_id"] for t in tf[0]["value"]["transforms"]} if tf else set()
    roots = sorted(parents - children)
    flange_err = []
    for m in tf[:: max(1, len(tf) // 5)][:5]:
        j = js_at.get(m["logTime"])
        if j is None:
            continue
        r = subprocess.run([exe, "model", "--q", ",".join(repr(x) for x in j["position"]), "--json"],
                           capture_output=True, text=True, timeout=60)
        check(r.returncode == 0, "singularis model: %s" % r.stderr[-500:])
        if r.returncode != 0:
            continue
        f = json.loads(r.stdout)["flange"]
        try:
            R, p = compose(m["value"], roots[0], f["frame"])
        except (KeyError, IndexError) as e:
            check(False, "cannot compose /tf from %s to %s: %s" % (roots, f["frame"], e))
            continue
        flange_err.append((norm(diff(p, f["position"])), norm(diff(R, f["rotation"]))))
    check(len(flange_err) == 5 and max(e for e, _ in flange_err) < 1e-9 and max(e for _, e in flange_err) < 1e-9,
          "/tf composed to the flange vs singularis model: %s" % flange_err)

    # Time: epoch + simulated time.
    times = [int(e["time"]) for e in events if "time" in e]
    check(len(times) > 10, "%d time messages" % len(times))
    epoch = min(times) // 1000000000 * 1000000000 if times else 0
    check(all(b >= a for a, b in zip(times, times[1:])), "time went back")
    check(all((t - epoch) % 1000000 == 0 for t in times), "time messages not on whole ms of simulated time")
    bad = [m for m in js if int(m["logTime"]) != int(m["value"]["header"]["stamp"]["sec"]) * 10**9
           + int(m["value"]["header"]["stamp"]["nanosec"]) or (int(m["logTime"]) - epoch) % 1000000 != 0]
    check(not bad, "%d /joint_states frames whose log time is not their stamp on the simulated timeline" % len(bad))
    if times and js:
        check(abs(times[-1] - int(js[-1]["logTime"])) < 50 * 1000000,
              "last time %d vs last joint state %s" % (times[-1], js[-1]["logTime"]))
        span = (int(js[-1]["logTime"]) - int(js[0]["logTime"])) / 1e9
        # Best effort and a client that may lag on a loaded machine (the bridge stops 5 s after the
        # run): not every joint state arrives, but they span most of the run.
        check(5.0 < span <= 20.01, "simulated span of /joint_states: %.3f s (20 s run)" % span)

    # Parameters.
    params = next((e["parameters"] for e in events if e.get("id") == "all"), [])
    pv = {p["name"]: p["value"] for p in params}
    check(pv.get("/paper/law") == "paper" and pv.get("/dls/law") == "dls" and pv.get("/paper/transfer_time") == 0.3,
          "parameters: %s" % {k: pv.get(k) for k in ("/paper/law", "/dls/law", "/paper/transfer_time")})
    check(pv.get("/robot_description") == open(URDF, encoding="utf-8").read(), "/robot_description parameter")
    statuses = [e["status"] for e in events if "status" in e]
    check(any(s["level"] == 2 and "read only" in s["message"] for s in statuses), "setParameters not refused: %s" % statuses)
    check(any(s["level"] == 2 and "only on 'singularis/switch/request'" in s["message"] for s in statuses),
          "a client channel on torque was not refused: %s" % statuses)

    # clientPublish: the switch took effect in the recording.
    switched = [s for s in statuses if s["message"].startswith("switched") and "activated dls" in s["message"]]
    check(len(switched) == 1 and switched[0]["level"] == 0, "no 'switched ... activated dls' answer: %s" % statuses)
    refused = [s for s in statuses if "refused" in s["message"] and s["level"] == 2 and "no_such_controller" in s["message"]]
    check(len(refused) == 1, "the switch to no_such_controller was not refused by the deployment: %s" % statuses)
    if switched:
        effective = support.check_switch_in_recording(check, node, MCAP_TOPIC, rec, switched[0]["message"], "paper", "dls")
        print("bridge.foxglove: deploy %.1f s wall for 20 s simulated; switch effective at cycle %d; %d time messages; "
              "/tf vs URDF %.2g m; flange vs model %.2g m"
              % (deploy_wall, effective if effective is not None else -1, len(times), worst_p, max(e for e, _ in flange_err) if flange_err else -1))
finally:
    shutil.rmtree(tmp, ignore_errors=True)
sys.exit(cli.finish())
