#!/usr/bin/env python3
"""What DDS Security costs (docs/security.md): one topic hop and the start of a deployment, secure
against plain, reported as ratios and medians.

  figures.py BUILD_BIN DEPLOY_DIR [--runs N] [--domain D] [--record] [--starts-only]

* Hop: build/bin/bench_hop (two processes, the framework path beside a raw Fast DDS pair in the
  same run) without and with --keystore (the framework path secured, the raw path plain), runs
  alternating. The raw path is each run's peer: the secure run's framework/raw ratio over the plain
  run's is security's cost on a hop, independent of how loaded the machine was.
* Realtime loop: the shipped realtime split wrist crossing and its secure twin, under the normal
  scheduler (copies without <scheduling> and budgets), --realtime-seconds each, alternating: the
  plant's steps without a fresh command (commands_missing) per step, median, and the ratio.
* Start: the lockstep split wrist crossing (three processes), plain and secured, `deploy
  --duration 0.1`, alternating: median wall time from the command to its exit (discovery, the
  handshakes, the match wait, 100 cycles, the stop), and how many secure starts stalled and were
  made again (docs/security.md, "Limits"). --record: each start with `--record` (the recorder, a
  fourth participant, running before the processes start). --starts-only: this part alone.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

ap = argparse.ArgumentParser()
ap.add_argument("bin")
ap.add_argument("deploy")
ap.add_argument("--runs", type=int, default=3)
ap.add_argument("--domain", type=int, default=42)
ap.add_argument("--samples", type=int, default=2000)
ap.add_argument("--skip-hop", action="store_true")
ap.add_argument("--record", action="store_true")
ap.add_argument("--starts-only", action="store_true")
ap.add_argument("--realtime-seconds", type=float, default=10.0)
a = ap.parse_args()
a.deploy = os.path.abspath(a.deploy)
a.bin = os.path.abspath(a.bin)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "support"))
from run_checks import copy_of, counter  # noqa: E402


def hop(extra):
    r = subprocess.run([os.path.join(a.bin, "bench_hop"), "--samples", str(a.samples), "--rounds", "3", "--domain",
                        str(a.domain), *extra], capture_output=True, text=True, timeout=600)
    m = re.search(r"^all\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)", r.stdout, re.M)
    if r.returncode != 0 or not m:
        print("bench_hop failed:", r.returncode, r.stdout[-1500:], r.stderr[-1500:])
        return None
    return [float(x) for x in m.groups()]  # fw p50, raw p50, fw p99, raw p99 (us)


with tempfile.TemporaryDirectory() as tmp:
    ks = os.path.join(tmp, "hop-ks")
    plain, secure = [], []
    for i in range(0 if (a.skip_hop or a.starts_only) else a.runs):
        for kind, extra, out in (("plain", [], plain), ("secure", ["--keystore", ks], secure)):
            v = hop(extra)
            if v:
                out.append(v)
                print("hop %s run %d: framework p50 %.1f us, raw p50 %.1f us, framework p99 %.1f, raw p99 %.1f" %
                      (kind, i + 1, *v))
    if plain and secure:
        rp = statistics.median(v[0] / v[1] for v in plain)
        rs = statistics.median(v[0] / v[1] for v in secure)
        rp99 = statistics.median(v[2] / v[3] for v in plain)
        rs99 = statistics.median(v[2] / v[3] for v in secure)
        print("hop: framework/raw p50 plain %.2fx, secure %.2fx: security costs %.2fx on p50 (p99: %.2fx vs %.2fx: %.2fx)"
              % (rp, rs, rs / rp, rp99, rs99, rs99 / rp99))

    src = copy_of(os.path.join(a.deploy, "wrist-crossing-split.xml"), a.deploy, tmp)
    text = open(src).read()
    i = text.index("  <process ")
    sec = os.path.join(tmp, "secure-split.xml")
    open(sec, "w").write(text[:i] + '  <security keystore="ks"/>\n' + text[i:])
    subprocess.run([os.path.join(a.bin, "singularis"), "security", "init", sec], check=True, capture_output=True)
    times = {"plain": [], "secure": []}
    stalls = 0
    for i in range(a.runs * 2):
        for kind, f in (("plain", src), ("secure", sec)):
            t0 = time.monotonic()
            rec = ["--record", os.path.join(tmp, "start.mcap"), "--overwrite"] if a.record else []
            r = subprocess.run([os.path.join(a.bin, "singularis"), "deploy", f, "--domain", str(a.domain + 1),
                                "--duration", "0.1", *rec], capture_output=True, text=True, timeout=600)
            dt = time.monotonic() - t0
            n = r.stderr.count("the secure start stalled")
            stalls += n
            print("start %s run %d: %.2f s, exit %d%s" % (kind, i + 1, dt, r.returncode,
                                                         ", %d stalled start(s) made again" % n if n else ""))
            if r.returncode == 0:
                times[kind].append(dt)
    if times["plain"] and times["secure"]:
        mp, ms = statistics.median(times["plain"]), statistics.median(times["secure"])
        print("start: median plain %.2f s, secure %.2f s (%.2fx); secure max %.2f s; %d of %d secure starts stalled "
              "and were made again" % (mp, ms, ms / mp, max(times["secure"]), stalls, len(times["secure"])))
    if a.starts_only:
        sys.exit(0)

    # ---- the realtime loop ----
    miss = {"plain": [], "secure": []}
    rt_plain = copy_of(os.path.join(a.deploy, "wrist-crossing-realtime-split.xml"), a.deploy, tmp, scheduling=False,
                       budgets=False)
    rt_secure = copy_of(os.path.join(a.deploy, "wrist-crossing-realtime-split-secure.xml"), a.deploy, tmp,
                        scheduling=False, budgets=False)
    subprocess.run([os.path.join(a.bin, "singularis"), "security", "init", rt_secure], check=True, capture_output=True)
    for i in range(a.runs):
        for kind, f in (("plain", rt_plain), ("secure", rt_secure)):
            r = subprocess.run([os.path.join(a.bin, "singularis"), "deploy", f, "--domain", str(a.domain + 2),
                                "--duration", str(a.realtime_seconds)], capture_output=True, text=True, timeout=300)
            steps, missing = counter(r.stderr, "steps"), counter(r.stderr, "commands_missing")
            print("realtime %s run %d: exit %d, steps %s, commands_missing %s" % (kind, i + 1, r.returncode, steps,
                                                                                 missing))
            if steps:
                miss[kind].append(missing / steps)
    if miss["plain"] and miss["secure"]:
        mp, ms = statistics.median(miss["plain"]), statistics.median(miss["secure"])
        print("realtime: steps without a fresh command, median plain %.2f %%, secure %.2f %% (%.1fx)" %
              (100 * mp, 100 * ms, ms / mp if mp > 0 else float("inf")))
