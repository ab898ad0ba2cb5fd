#!/usr/bin/env python3
"""The live bridge's figures: its added latency, and what it costs the realtime loop.

  bench/bridge/latency.py build/bin/singularis [--runs 3] [--domain 193]
                          [--deployment deploy/wrist-crossing-realtime-split.xml] [--json FILE]

Each run deploys the realtime split wrist crossing four times, one after the other, so that all
three see the same background:
  none    no bridge;
  record  `singularis record --deployment FILE` beside it instead (the peer: one more process
          with a reader on every topic, as the bridge has);
  idle    `singularis bridge --deployment FILE` running (its readers matched), no client;
  client  the same with a client (tools/bridge-check/client.mjs: Foxglove's FoxgloveClient over
          `ws`) subscribed to every channel, receiving every message (--no-decode: it does not
          decode them, so that the figure is the transport's, not the decoder's);
  page    the same client, and the web view open beside it in Debian's headless Chromium
          (tools/bridge-check/open-page.mjs; --no-page leaves this case out): the client's added
          latency with the page subscribed, and the page's own display lag: from the bridge's
          reception of a joint state (its /joint_states stamp) to the page drawing it, sampled
          every 200 ms.
From each deployment's report: the plant's row (cycles, exec p50/p99, jitter p50/p99/max, late,
missed) and its commands_missing, and the missed cycles summed over all components. With a client:
the added latency of every loop-topic message, from the bridge's DDS reception (the frame's
timestamp, the sample's reception_timestamp, CLOCK_REALTIME) to the client's reception of the
decoded frame (Node's performance.timeOrigin + now(), the same host clock), p50 and p99 per run.
Prints the medians over the runs and the ratios bridge + client / none and bridge + client / record
of the same runs; not a
test: nothing is asserted.
"""
import argparse
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLIENT = os.path.join(ROOT, "tools", "bridge-check", "client.mjs")
PAGE = os.path.join(ROOT, "tools", "bridge-check", "open-page.mjs")
LOOP = {"joint_state", "joint_state_truth", "model_state", "region_state", "task_reference", "torque"}
ROW = ["cycles", "exec_p50", "exec_p99", "exec_max", "jitter_p50", "jitter_p99", "jitter_max", "late", "missed"]


def report_figures(stderr):
    """The plant row, commands_missing and the missed cycles of all components."""
    out, missed = {}, 0
    for line in stderr.splitlines():
        f = line.split()
        if len(f) == 15 and f[3].isdigit():
            missed += int(f[11])
            if f[1] == "plant":
                out.update({k: float(v) for k, v in zip(ROW, f[3:12])})
        m = re.search(r"commands_missing (\d+)", line)
        if m:
            out["commands_missing"] = float(m.group(1))
    out["missed_all"] = float(missed)
    return out


def wait_file(path, proc, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if os.path.exists(path) and open(path).read().strip():
            return open(path).read().strip()
        if proc.poll() is not None:
            raise RuntimeError("exited before it was ready: %s" % proc.stderr.read()[-1000:])
        time.sleep(0.05)
    raise RuntimeError("not ready within %d s" % timeout)


def percentile(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))] if v else float("nan")


def deploy(exe, dep, domain):
    r = subprocess.run([exe, "deploy", dep, "--domain", str(domain)], capture_output=True, text=True, timeout=300)
    if r.returncode != 0:
        print(r.stderr[-2000:], file=sys.stderr)
    return report_figures(r.stderr)


def run_with_recorder(exe, dep, domain, tmp):
    ready, out = os.path.join(tmp, "record.ready"), os.path.join(tmp, "run.mcap")
    for p in (ready, out):
        if os.path.exists(p):
            os.remove(p)
    rec = subprocess.Popen([exe, "record", "--output", out, "--deployment", dep, "--domain", str(domain),
                            "--ready-file", ready, "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    try:
        wait_file(ready, rec, 60)
        return deploy(exe, dep, domain)
    finally:
        rec.send_signal(signal.SIGINT)
        rec.communicate(timeout=60)


def run_with_bridge(exe, dep, domain, tmp, with_client, with_page=False):
    ready, client_ready, got, page_ready = (os.path.join(tmp, n) for n in ("bridge.ready", "client.ready",
                                                                           "client.jsonl", "page.ready"))
    for p in (ready, client_ready, got, page_ready):
        if os.path.exists(p):
            os.remove(p)
    bridge = subprocess.Popen([exe, "bridge", "--deployment", dep, "--domain", str(domain), "--port", "0",
                               "--ready-file", ready, "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True)
    client = page = None
    page_out = ""
    try:
        port = wait_file(ready, bridge, 60)
        if with_page:
            page = subprocess.Popen(["node", PAGE, "http://127.0.0.1:%s/" % port, "--ready", page_ready],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            wait_file(page_ready, page, 90)
        if with_client:
            client = subprocess.Popen(["node", CLIENT, "ws://127.0.0.1:%s" % port, got, "--ready", client_ready,
                                       "--expect", ",".join(sorted(LOOP)), "--no-bytes", "--no-decode"],
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            wait_file(client_ready, client, 60)
        figures = deploy(exe, dep, domain)
    finally:
        if page is not None:
            page.send_signal(signal.SIGTERM)
            page_out, _ = page.communicate(timeout=60)
        bridge.send_signal(signal.SIGINT)
        bridge.communicate(timeout=60)
        if client is not None:
            client.communicate(timeout=60)
    if with_page and page_out.strip():
        lags = json.loads(page_out.strip().splitlines()[-1])["lagsMs"]
        figures["page_lag_p50_ms"] = percentile(lags, 0.50)
        figures["page_lag_p99_ms"] = percentile(lags, 0.99)
    if with_client:
        lat = []
        with open(got) as fh:
            for line in fh:
                j = json.loads(line)
                if j.get("topic") in LOOP:
                    lat.append((int(j["recvNs"]) - int(j["logTime"])) / 1000.0)
        figures["latency_p50_us"] = percentile(lat, 0.50)
        figures["latency_p99_us"] = percentile(lat, 0.99)
        figures["messages"] = float(len(lat))
    return figures


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exe")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--domain", type=int, default=193)
    ap.add_argument("--deployment", default=os.path.join(ROOT, "deploy", "wrist-crossing-realtime-split.xml"))
    ap.add_argument("--json")
    ap.add_argument("--no-page", action="store_true")
    a = ap.parse_args()
    exe = os.path.abspath(a.exe)
    dep = os.path.abspath(a.deployment)
    results = {"none": [], "record": [], "idle": [], "client": []}
    if not a.no_page:
        results["page"] = []
    tmp = tempfile.mkdtemp(prefix="bench-bridge-")
    try:
        for i in range(a.runs):
            results["none"].append(deploy(exe, dep, a.domain))
            results["record"].append(run_with_recorder(exe, dep, a.domain, tmp))
            results["idle"].append(run_with_bridge(exe, dep, a.domain, tmp, False))
            results["client"].append(run_with_bridge(exe, dep, a.domain, tmp, True))
            if not a.no_page:
                results["page"].append(run_with_bridge(exe, dep, a.domain, tmp, True, True))
            print("run %d: %s" % (i + 1, json.dumps(results)), file=sys.stderr)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    keys = ROW + ["commands_missing", "missed_all", "latency_p50_us", "latency_p99_us", "messages",
                  "page_lag_p50_ms", "page_lag_p99_ms"]
    med = {c: {k: statistics.median([r.get(k, float("nan")) for r in rs]) for k in keys} for c, rs in results.items()}
    def ratio(x, y):
        return "%.2f" % (x / y) if x == x and y == y and y != 0 else "-"

    cases = ["none", "record", "idle", "client"] + ([] if a.no_page else ["page"])
    print("| figure (median of %d runs) | none | recorder | idle bridge | bridge + client |%s client / none | "
          "client / recorder |%s" % (a.runs, "" if a.no_page else " + page |", "" if a.no_page else " page / client |"))
    print("|---" * (len(cases) + 3 + (0 if a.no_page else 1)) + "|")
    for k in keys:
        v = [med[x][k] for x in cases]
        row = " | ".join("%.1f" % x if x == x else "-" for x in v)
        extra = "" if a.no_page else " | %s" % ratio(v[4], v[3])
        print("| %s | %s | %s | %s%s |" % (k, row, ratio(v[3], v[0]), ratio(v[3], v[1]), extra))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"runs": results, "medians": med}, f, indent=1)


if __name__ == "__main__":
    main()
