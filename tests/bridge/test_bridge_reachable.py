#!/usr/bin/env python3
"""The bridge stays reachable under connection exhaustion (issue 22 item 9).

  test_bridge_reachable.py EXE DEPLOY_DIR TOOLS_DIR DOMAIN

A bridge (--idle-timeout 3 --handshake-timeout 3 --max-per-address 8 --max-clients 64) serves the
realtime controller swap (deploy/controller-swap.xml under the normal scheduler: 25 s of wall-clock
time, longer than the attack; the lockstep swap ends its 25 simulated seconds in about one on a
quiet machine, before the attack is over) to one real
client (tools/bridge-check's client.mjs, from 127.0.0.1) while, from other loopback addresses
(other hosts to the server):
  * 100 idle clients (a completed WebSocket handshake, then silence: they never read nor answer
    a ping) from 127.0.0.2-6, 20 each: 8 per address are let in, the other 12 get 503 at once;
    the ones let in are closed by the server within the idle timeout + 2 s of close handshake;
  * a slowloris from 127.0.0.7: 20 connections sending a handshake one byte every 1.5 s: 8 get in,
    12 are refused, and the 8 are dropped at the handshake deadline although they keep sending;
  * meanwhile a second real client from 127.0.0.1 connects and is served.
The first real client keeps its frames throughout the attack: every frame the bridge took from DDS
during it reaches the client within 2 s of the bridge's reception (the frame's timestamp, with
--log-time receive; the bridge's queue, its server thread and the socket), and frames keep coming
(no gap of more than 5 s: a loaded machine may stall the loop itself); the second got
frames too.
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from raw_ws import RawWs  # noqa: E402
import bridge_support as support  # noqa: E402

exe, deploy_dir, tools_dir, domain = sys.argv[1:5]
deploy_dir, tools_dir = os.path.abspath(deploy_dir), os.path.abspath(tools_dir)
cli = CliCheck(exe, "bridge", "bridge.reachable")
check = cli.check
CLIENT = os.path.join(tools_dir, "bridge-check", "client.mjs")
node = shutil.which("node")
if node is None or not os.path.isdir(os.path.join(tools_dir, "bridge-check", "node_modules")):
    check(False, "node or tools/bridge-check/node_modules missing: run tools/setup.sh")
    sys.exit(cli.finish())
IDLE_S, HANDSHAKE_S, PER_ADDRESS = 3, 3, 8


def closed_within(sock, seconds):
    """Reads until the server closes (EOF or reset); True if it does within `seconds`."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        sock.settimeout(max(0.05, end - time.monotonic()))
        try:
            if not sock.recv(65536):
                return True
        except socket.timeout:
            return False
        except OSError:
            return True
    return False


def idle_wave(port, results):
    """100 handshakes from 127.0.0.2-6: (accepted sockets, refused count, other answers)."""
    accepted, refused, other = [], 0, []
    for a in range(2, 7):
        for _ in range(20):
            try:
                w = RawWs(port, timeout=10, source="127.0.0.%d" % a)
            except OSError as e:
                other.append(str(e))
                continue
            if w.response.startswith("HTTP/1.1 101"):
                accepted.append(w)
            elif w.response.startswith("HTTP/1.1 503"):
                refused += 1
                w.close()
            else:
                other.append(w.response.splitlines()[0] if w.response else "")
                w.close()
    results["idle"] = (accepted, refused, other, time.monotonic())


def slowloris(port, results):
    """20 connections from 127.0.0.7, a handshake byte every 1.5 s."""
    head = (b"GET / HTTP/1.1\r\nHost: localhost\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
            b"Sec-WebSocket-Version: 13\r\n")
    socks, refused = [], 0
    for _ in range(20):
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.bind(("127.0.0.7", 0))
        s.connect(("127.0.0.1", port))
        s.settimeout(0.3)
        try:
            data = s.recv(4096)  # refused at once: 503 then close
            if data.startswith(b"HTTP/1.1 503"):
                refused += 1
                s.close()
                continue
        except socket.timeout:
            pass
        socks.append([s, time.monotonic(), None])  # socket, connected at, dropped at
    for i in range(len(head)):
        live = [x for x in socks if x[2] is None]
        if not live or i * 1.5 > HANDSHAKE_S + 6:
            break
        for x in live:
            try:
                x[0].send(head[i:i + 1])
                x[0].settimeout(0.01)
                if x[0].recv(4096) == b"":
                    x[2] = time.monotonic()
            except socket.timeout:
                pass
            except OSError:
                x[2] = time.monotonic()
        time.sleep(1.5)
    results["slowloris"] = (socks, refused)


tmp = tempfile.mkdtemp(prefix="bridge-reachable-")
try:
    dep = copy_of(os.path.join(deploy_dir, "controller-swap.xml"), deploy_dir, tmp, scheduling=False, budgets=False)
    window = [0, 0]
    ready = os.path.join(tmp, "bridge.ready")
    bridge = subprocess.Popen([exe, "bridge", "--deployment", dep, "--domain", domain, "--port", "0", "--ready-file",
                               ready, "--log-time", "receive", "--idle-timeout", str(IDLE_S), "--handshake-timeout", str(HANDSHAKE_S),
                               "--max-per-address", str(PER_ADDRESS), "--max-clients", "64", "--read-only"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    clients = []
    results = {}
    try:
        port = support.wait_file(check, ready, bridge, 60, "the bridge")
        if port is not None:
            port = int(port)
            got1, got2 = os.path.join(tmp, "c1.jsonl"), os.path.join(tmp, "c2.jsonl")
            c1_ready = os.path.join(tmp, "c1.ready")
            clients.append(subprocess.Popen([node, CLIENT, "ws://127.0.0.1:%d" % port, got1, "--ready", c1_ready,
                                             "--expect", "joint_state", "--no-bytes", "--no-decode"],
                                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
            if support.wait_file(check, c1_ready, clients[0], 60, "the real client") is not None:
                deploy = subprocess.Popen([exe, "deploy", dep, "--domain", domain, "--duration", "3000", "--quiet"],
                                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                time.sleep(2.0)
                window[0] = time.time_ns()
                attacks = [threading.Thread(target=idle_wave, args=(port, results)),
                           threading.Thread(target=slowloris, args=(port, results))]
                for t in attacks:
                    t.start()
                time.sleep(1.0)
                # A second real client from the same host as the first, during the attack.
                clients.append(subprocess.Popen([node, CLIENT, "ws://127.0.0.1:%d" % port, got2, "--no-bytes",
                                                 "--no-decode"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                                text=True))
                for t in attacks:
                    t.join(timeout=60)
                accepted, refused, other, t_done = results.get("idle", ([], 0, ["no result"], 0))
                check(len(accepted) == 5 * PER_ADDRESS and refused == 100 - 5 * PER_ADDRESS and not other,
                      "idle wave: %d let in (expected %d), %d refused with 503 (expected %d), other: %s"
                      % (len(accepted), 5 * PER_ADDRESS, refused, 100 - 5 * PER_ADDRESS, other[:3]))
                still = [w for w in accepted if not closed_within(w.sock, max(0.5, t_done + IDLE_S + 4 - time.monotonic()))]
                check(not still, "%d idle clients still open %.1f s after they went silent" % (len(still), IDLE_S + 4))
                for w in accepted:
                    w.close()
                socks, s_refused = results.get("slowloris", ([], 0))
                dropped = [x[2] - x[1] for x in socks if x[2] is not None]
                check(len(socks) == PER_ADDRESS and s_refused == 20 - PER_ADDRESS,
                      "slowloris: %d let in, %d refused (expected %d, %d)" % (len(socks), s_refused, PER_ADDRESS,
                                                                            20 - PER_ADDRESS))
                check(len(dropped) == len(socks) and all(d < HANDSHAKE_S + 2.5 for d in dropped),
                      "slowloris connections dropped after %s s (deadline %d s), %d never"
                      % ([round(d, 1) for d in dropped], HANDSHAKE_S, len(socks) - len(dropped)))
                for x in socks:
                    x[0].close()
                window[1] = time.time_ns()
                time.sleep(1.0)
                check(deploy.poll() is None, "the deployment ended during the attack: %s" % deploy.stderr.read()[-800:])
                r_out, r_err = support.stop(check, deploy, signal.SIGINT, 60)
                check(deploy.returncode == 0, "deploy after SIGINT: exit %d: %s" % (deploy.returncode, r_err[-1500:]))
    finally:
        b_out, b_err = support.stop(check, bridge, signal.SIGINT, 60)
        for c in clients:
            try:
                c.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                c.kill()
                c.communicate()
                check(False, "a real client did not end when the bridge closed")
    check(bridge.returncode == 0, "bridge exit %s: %s" % (bridge.returncode, b_err[-1500:]))
    for i, path in enumerate([os.path.join(tmp, "c1.jsonl"), os.path.join(tmp, "c2.jsonl")]):
        msgs, summary = support.read_jsonl(path) if os.path.exists(path) else ([], None)
        check(summary is not None, "real client %d: no summary" % (i + 1))
        recv = sorted((int(m["logTime"]), int(m["recvNs"])) for m in msgs if m["topic"] == "joint_state")
        check(len(recv) > 0, "real client %d got no joint state" % (i + 1))
        if i == 0 and recv and window[1] > 0:
            during = [(t, r) for t, r in recv if window[0] <= t <= window[1]]
            late = max([(r - t) / 1e9 for t, r in during] or [99])
            times = [t for t, _ in during]
            edges = [(times[0] - window[0]) / 1e9, (window[1] - times[-1]) / 1e9] if times else [99, 99]
            worst = max([(b - a) / 1e9 for a, b in zip(times, times[1:])] + edges)
            check(late < 2.0, "a frame reached the real client %.2f s after the bridge took it, during the attack" % late)
            check(worst < 5.0, "the real client's frames stopped for %.2f s during the attack (%.1f s, %d frames)"
                  % (worst, (window[1] - window[0]) / 1e9, len(during)))
            print("bridge.reachable: attack %.1f s; real client: %d joint states in it, largest delay from the "
                  "bridge's reception %.3f s, longest gap %.3f s; second client: %d joint states"
                  % ((window[1] - window[0]) / 1e9, len(during), late, worst,
                                                      len([m for m in support.read_jsonl(os.path.join(tmp, "c2.jsonl"))[0]
                                                           if m["topic"] == "joint_state"])
                                                      if os.path.exists(os.path.join(tmp, "c2.jsonl")) else 0))
finally:
    shutil.rmtree(tmp, ignore_errors=True)
sys.exit(cli.finish())
