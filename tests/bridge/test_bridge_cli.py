#!/usr/bin/env python3
"""The live bridge (singularis bridge), end to end.

  test_bridge_cli.py EXE DEPLOY_DIR TOOLS_DIR MODE DOMAIN

Modes:
  live      the three-process lockstep wrist crossing (deploy/wrist-crossing-split.xml), run with
            deploy --record --extra-readers 1 while a bridge (started first, --deployment, default
            best-effort readers) serves it to a Node client built on Foxglove's packages
            (tools/bridge-check: FoxgloveClient of @foxglove/ws-protocol over `ws`, MessageReader of
            @foxglove/omgidl-serialization). The client sees every loop topic advertised with
            encoding cdr and the recording's schema name and text; it decodes every message.
            Compared with the recording of the same run (read by tools/mcap-check): every received
            message of a loop topic has the bytes and the decoded sample of the recorded message of
            the same topic and stamp. Accounting: the bridge took at most what the recorder has (best-effort), each
            sample reached the client or was counted as dropped (sent + dropped == received, the
            client got exactly `sent`), and the client got at least a tenth of every loop topic.
  reliable  the same with bridge --reliable and without --deployment (--plugin singularis_components:
            it finds the topics as their writers appear, and the client subscribes to each channel
            as it is advertised): the writers wait for its reliable readers, so the bridge took from
            DDS exactly what the recorder has, per topic (a few of the first samples may have come
            before the client's subscription: sent + dropped <= taken).
  errors    bad options exit 2 with one line naming the option; a busy port exits 1 with one
            message; plain HTTP: / is the web view, other paths 404, a POST 400; SIGTERM ends with exit 0 and the summary.
  hostile   raw-socket clients: garbage instead of a handshake (400), garbage frames (close 1002),
            an oversize frame (close 1009), invalid JSON, deeply nested JSON, a binary message, a
            subscription to an unknown channel (status errors). Then, while the lockstep split
            deployment runs, a client that subscribes to every channel and never reads, and one that
            reads everything but torque (unsubscribed): the bridge (--queue 4) drops instead of
            blocking (the deployment ends normally, every loop sample the bridge took was sent or
            counted as dropped once per subscribed client, some were dropped); the reader's frames
            have the protocol's layout, log times within the run, and no torque. The bridge keeps
            serving a new client, and ends on SIGINT with exit 0.
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import struct
import tempfile
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from raw_ws import RawWs, close_code, is_text_op  # noqa: E402
import bridge_support as support  # noqa: E402

exe, deploy_dir, tools_dir, mode, domain = sys.argv[1:6]
deploy_dir, tools_dir = os.path.abspath(deploy_dir), os.path.abspath(tools_dir)
domain = int(domain)
cli = CliCheck(exe, "bridge", "bridge." + mode)
check = cli.check
LOOP = ["joint_state", "joint_state_truth", "model_state", "region_state", "task_reference", "torque"]
CLIENT = os.path.join(tools_dir, "bridge-check", "client.mjs")
MCAP_CHECK = os.path.join(tools_dir, "mcap-check", "check.mjs")


def live(reliable=False):
    node = shutil.which("node")
    for d in (CLIENT, MCAP_CHECK):
        if node is None or not os.path.isdir(os.path.join(os.path.dirname(d), "node_modules")):
            check(False, "node or %s/node_modules missing: run tools/setup.sh" % os.path.dirname(d))
            return
    tmp = tempfile.mkdtemp(prefix="bridge-live-")
    try:
        dep = copy_of(os.path.join(deploy_dir, "wrist-crossing-split.xml"), deploy_dir, tmp, budgets=False)
        ready, client_ready = os.path.join(tmp, "bridge.ready"), os.path.join(tmp, "client.ready")
        rec, got = os.path.join(tmp, "run.mcap"), os.path.join(tmp, "client.jsonl")
        cmd = [exe, "bridge", "--domain", str(domain), "--port", "0", "--ready-file", ready, "--log-time", "receive"]
        cmd += ["--reliable", "--plugin", "singularis_components"] if reliable else ["--deployment", dep]
        bridge = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        client = None
        b_out = b_err = c_err = ""
        try:
            port = support.wait_file(check, ready, bridge, 60, "the bridge")
            if port is None:
                return
            expect = [] if reliable else ["--expect", ",".join(LOOP)]  # discovery: no topic yet
            # The robot's derived channels are bridge.foxglove's subject: not subscribed here.
            expect += ["--skip", "/robot_description,/joint_states,/tf"]
            client = subprocess.Popen([node, CLIENT, "ws://127.0.0.1:%s" % port, got, "--ready", client_ready]
                                      + expect, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            if support.wait_file(check, client_ready, client, 60, "the Node client") is None:
                return
            r = subprocess.run([exe, "deploy", dep, "--domain", str(domain), "--record", rec, "--extra-readers", "1",
                                "--quiet"], capture_output=True, text=True, timeout=240)
            check(r.returncode == 0, "deploy failed (%d): %s" % (r.returncode, r.stderr[-1500:]))
        finally:
            # On SIGINT the bridge first sends what it has queued (up to 5 s), then closes.
            b_out, b_err = support.stop(check, bridge, signal.SIGINT, 60)
            c_err = support.end_client(check, client)
        check(bridge.returncode == 0, "bridge exit %s: %s" % (bridge.returncode, b_err[-1500:]))
        check(client.returncode == 0, "Node client exit %s: %s" % (client.returncode, c_err[-1500:]))
        table, last = support.summary_counts(b_out)
        check(last is not None, "no summary line in the bridge's output: %s" % b_out[-800:])
        if last is not None:
            check(int(last.group(1)) == 1, "summary: %s clients, expected 1" % last.group(1))
        received, summary = support.read_jsonl(got)
        check(summary is not None, "the client wrote no summary (did the bridge close the connection?)")
        if summary is None:
            return
        check(summary["decodeErrors"] == 0, "%d messages did not decode" % summary["decodeErrors"])
        info = summary["serverInfo"] or {}
        check(info.get("name") == "singularis bridge" and info.get("metadata", {}).get("domain") == str(domain),
              "serverInfo: %s" % info)

        n_got, n_rec = support.check_against_recording(check, node, MCAP_CHECK, rec, received, summary, table, LOOP,
                                                       exact=reliable)
        print("bridge.%s: loop topics: %d messages received of %d recorded; %s" % (
            mode, n_got, n_rec, last.group(0) if last else "no summary"))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def errors():
    def one_line(r, code, needle, what):
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        check(r.returncode == code, "%s: exit %d, expected %d (stderr: %s)" % (what, r.returncode, code, r.stderr[-600:]))
        check(len(lines) == 1 and needle in lines[0], "%s: expected one line with '%s', got: %s" % (what, needle, r.stderr[-600:]))

    one_line(cli.run("--bogus"), 2, "--bogus", "unknown option")
    one_line(cli.run("--port", "70000"), 2, "--port", "port out of range")
    one_line(cli.run("--port", "x"), 2, "port", "port not a number")
    one_line(cli.run("--topics", "a", "--all"), 2, "--topics and --all", "--topics with --all")
    one_line(cli.run("--domain", "300"), 2, "domain", "bad domain")
    one_line(cli.run("--queue", "0"), 2, "--queue", "bad queue")
    one_line(cli.run("extra"), 2, "extra", "positional argument")
    one_line(cli.run("--plugin", "no_such_plugin_xyz"), 2, "no_such_plugin_xyz", "missing plugin")
    one_line(cli.run("--queue", "2.5"), 2, "got '2.5'", "fractional queue")
    one_line(cli.run("--deployment", "/no/such/dir/d.xml"), 2, "/no/such/dir/d.xml", "missing deployment")
    one_line(cli.run("--keystore", "/no/such/keystore"), 2, "/no/such/keystore", "missing keystore")
    with tempfile.TemporaryDirectory() as tmp:
        bad = os.path.join(tmp, "bad.xml")
        with open(bad, "w") as f:
            f.write("<deployment>\n<bogus/>\n")
        one_line(cli.run("--deployment", bad), 2, bad + ":3", "malformed deployment")
        check(os.listdir(tmp) == ["bad.xml"], "files left beside the deployment: %s" % os.listdir(tmp))

    # A busy port: exit 1, one message naming it.
    busy = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    busy.bind(("127.0.0.1", 0))
    busy.listen(1)
    port = busy.getsockname()[1]
    try:
        r = subprocess.run([exe, "bridge", "--port", str(port), "--domain", str(domain)], capture_output=True,
                           text=True, timeout=60)
        one_line(r, 1, "127.0.0.1:%d" % port, "busy port")
        check("in use" in r.stderr, "busy port: the message does not say the port is in use: %s" % r.stderr)
    finally:
        busy.close()
    r = subprocess.run([exe, "bridge", "--address", "not-an-address", "--domain", str(domain)], capture_output=True,
                       text=True, timeout=60)
    one_line(r, 1, "not-an-address", "bad address")

    # SIGTERM with no client: exit 0 and the summary line.
    tmp = tempfile.mkdtemp(prefix="bridge-errors-")
    try:
        ready = os.path.join(tmp, "ready")
        p = subprocess.Popen([exe, "bridge", "--port", "0", "--domain", str(domain + 1), "--ready-file", ready],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if support.wait_file(check, ready, p, 30, "the bridge") is not None:
            # A plain HTTP GET of / is answered with the web view (bridge.browser tests it), of
            # an unknown path with 404, a request that is neither GET nor an upgrade with a
            # refusal; the bridge goes on.
            for request, status in ((b"GET / HTTP/1.1\r\nHost: x\r\n\r\n", "HTTP/1.1 200"),
                                    (b"GET /nothing HTTP/1.1\r\nHost: x\r\n\r\n", "HTTP/1.1 404"),
                                    (b"POST / HTTP/1.1\r\nHost: x\r\n\r\n", "HTTP/1.1 400"),
                                    (b"GET /recording.mcap HTTP/1.1\r\nHost: x\r\n\r\n", "HTTP/1.1 404")):
                with socket.create_connection(("127.0.0.1", int(open(ready).read())), timeout=10) as s:
                    s.sendall(request)
                    answer = s.recv(4096).decode(errors="replace")
                check(answer.startswith(status), "%r answered with: %r (expected %s)" % (request[:20], answer[:200], status))
            p.send_signal(signal.SIGTERM)
        out, err = p.communicate(timeout=30)
        check(p.returncode == 0, "SIGTERM: exit %s (%s)" % (p.returncode, err[-600:]))
        check("singularis bridge: 0 clients, 0 messages sent, 0 dropped" in out, "SIGTERM: summary: %s" % out[-600:])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def hostile():
    tmp = tempfile.mkdtemp(prefix="bridge-hostile-")
    try:
        ready = os.path.join(tmp, "ready")
        dep = copy_of(os.path.join(deploy_dir, "wrist-crossing-split.xml"), deploy_dir, tmp, budgets=False)
        thread = None
        p = subprocess.Popen([exe, "bridge", "--port", "0", "--domain", str(domain), "--ready-file", ready,
                              "--deployment", dep, "--queue", "4", "--log-time", "receive",
                              # the client that never reads must stay (idle clients: bridge.reachable)
                              "--idle-timeout", "3600"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            port = support.wait_file(check, ready, p, 60, "the bridge")
            if port is None:
                return
            port = int(port)
            # Garbage instead of a handshake: 400, closed.
            c = RawWs(port, handshake=False)
            c.send_raw(bytes(range(256)) * 8 + b"\r\n\r\n")
            head = c.read_head()
            check(head.startswith("HTTP/1.1 400"), "garbage handshake answered with %r" % head[:200])
            c.close()
            # Valid clients that then misbehave.
            c = RawWs(port)
            check(c.response.startswith("HTTP/1.1 101") and "foxglove.websocket.v1" in c.response,
                  "handshake answered with %r" % c.response[:300])
            check(c.wait_for(is_text_op("serverInfo")) is not None, "no serverInfo")
            status = lambda: c.wait_for(is_text_op("status"))  # noqa: E731
            c.send_json({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 999}]})
            s = status()
            check(s is not None and "no channel 999" in json.loads(s[1])["message"]
                  and json.loads(s[1])["level"] == 2, "subscribe to an unknown channel: %s" % (s,))
            c.send_json({"op": "subscribe", "subscriptions": [{"id": -1, "channelId": 2 ** 40}]})
            check(status() is not None, "subscribe with bad ids: no status")
            c.send_frame(0x1, b"{{{ not json")
            check(status() is not None, "invalid JSON: no status")
            c.send_frame(0x1, b"[" * 60000)
            check(status() is not None, "deeply nested JSON: no status")
            c.send_json({"op": "launchMissiles"})
            s = status()
            check(s is not None and "launchMissiles" in json.loads(s[1])["message"], "unknown op: %s" % (s,))
            c.send_frame(0x2, b"\x01\x02\x03")
            check(status() is not None, "binary message: no status")
            c.send_frame(0x9, b"ping")
            check(c.wait_for(lambda op, pl: op == 0xA and pl == b"ping") is not None, "ping not answered")
            c.send_raw(b"\xff\xff\xff\xff" * 4)  # reserved bits, unknown opcode
            check(close_code(c.wait_for(lambda op, pl: op == 0x8)) == 1002, "garbage frame: no close 1002")
            check(c.closed_by_server(), "garbage frame: connection not closed")
            c.close()
            c = RawWs(port)
            c.send_raw(b"\x82\xff" + (1 << 40).to_bytes(8, "big") + b"mask")  # 1 TiB announced
            check(close_code(c.wait_for(lambda op, pl: op == 0x8)) == 1009, "oversize frame: no close 1009")
            c.close()
            c = RawWs(port)
            c.send_frame(0x1, b'{"op":"subscribe"}', mask=False)  # clients must mask
            check(close_code(c.wait_for(lambda op, pl: op == 0x8)) == 1002, "unmasked frame: no close 1002")
            c.close()
            # A client that subscribes to everything and never reads, during a run.
            slow = RawWs(port, receive_buffer=4096)
            adv = slow.wait_for(is_text_op("advertise"))
            channels = json.loads(adv[1])["channels"] if adv else []
            check(len(channels) >= len(LOOP), "advertised: %s" % [c["topic"] for c in channels])
            slow.send_json({"op": "subscribe", "subscriptions": [{"id": i + 1, "channelId": c["id"]}
                                                                 for i, c in enumerate(channels)]})
            slow.send_frame(0x9, b"subscribed")  # answered once the subscriptions are handled
            check(slow.wait_for(lambda op, pl: op == 0xA and pl == b"subscribed") is not None, "no pong")
            # And one that reads everything but torque (subscribed, then unsubscribed), in a thread,
            # checking each message frame's layout: opcode 1, u32 subscription id, u64 log time.
            reader = RawWs(port)
            sub_of = {c["topic"]: 100 + i for i, c in enumerate(channels)}
            reader.send_json({"op": "subscribe", "subscriptions": [{"id": sub_of[c["topic"]], "channelId": c["id"]}
                                                                   for c in channels]})
            reader.send_json({"op": "unsubscribe", "subscriptionIds": [sub_of.get("torque", 0)]})
            reader.send_frame(0x9, b"subscribed")
            check(reader.wait_for(lambda op, pl: op == 0xA and pl == b"subscribed") is not None, "reader: no pong")
            frames, bad, t0 = {}, [], time.time_ns()

            def read_all():
                try:
                    while True:
                        op, pl = reader.next_frame()
                        if op != 0x2:
                            continue
                        if len(pl) < 13 or pl[0] != 1:
                            bad.append(pl[:13])
                            continue
                        sub, ts = struct.unpack("<IQ", pl[1:13])
                        # A time of the run (its reception by the bridge), not a comparison of
                        # clocks: Fast DDS's reception_timestamp is its own read of the system
                        # clock, seen once (on a quiet machine) 1 frame ahead of this thread's later
                        # read, and once (CI-like fresh clone) 25 us before t0, which this thread
                        # read after the subscription's pong; so 0.5 s of slack on both sides, and
                        # the difference in the message.
                        now = time.time_ns()
                        if not t0 - 500_000_000 <= ts <= now + 500_000_000:
                            bad.append("log time %d outside the run (%.6f s after t0, %.6f s after now)"
                                       % (ts, (ts - t0) / 1e9, (ts - now) / 1e9))
                        frames[sub] = frames.get(sub, 0) + 1
                except (EOFError, OSError):
                    pass
            reader.sock.settimeout(None)
            thread = threading.Thread(target=read_all)
            thread.start()
            r = subprocess.run([exe, "deploy", dep, "--domain", str(domain), "--quiet"], capture_output=True,
                               text=True, timeout=240)
            check(r.returncode == 0, "deploy beside a client that does not read: exit %d: %s"
                  % (r.returncode, r.stderr[-1500:]))
            # The bridge still serves.
            check(p.poll() is None, "the bridge died: %s" % (p.stderr.read()[-800:] if p.poll() is not None else ""))
            c = RawWs(port)
            check(c.wait_for(is_text_op("advertise")) is not None, "a new client after the hostile ones: no advertise")
            c.close()
        finally:
            out, err = support.stop(check, p, signal.SIGINT, 60)
        check(p.returncode == 0, "SIGINT: exit %s (%s)" % (p.returncode, err[-600:]))
        if thread is not None:
            thread.join(60)
            check(not thread.is_alive(), "the reader did not see the connection end")
            check(not bad, "malformed message frames: %s" % bad[:3])
            check(frames.get(sub_of.get("torque")) is None, "torque was sent after its unsubscribe")
            for t in LOOP:
                check(t == "torque" or frames.get(sub_of.get(t), 0) > 0, "the reader got no %s" % t)
        table, last = support.summary_counts(out)
        check(last is not None and int(last.group(3)) > 0, "SIGINT: summary (some dropped expected): %s" % out[-600:])
        for t in LOOP:
            # Queued once per subscribed client: the slow one and (but for torque) the reader.
            rcv, sent, dropped = table.get(t, (0, 0, 0))
            queued = rcv * (1 if t == "torque" or thread is None else 2)
            check(rcv > 0 and sent + dropped == queued, "%s: received %d, sent %d + dropped %d, expected %d queued"
                  % (t, rcv, sent, dropped, queued))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


{"live": live, "reliable": lambda: live(True), "errors": errors, "hostile": hostile}[mode]()
cli.finish()
