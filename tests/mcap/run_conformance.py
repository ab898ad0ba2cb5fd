#!/usr/bin/env python3
"""Conformance test: files written by singularis_mcap (mcap_conformance_writer) are read with the
reference TypeScript MCAP reader and decoded with the reference omgidl CDR decoder
(tools/mcap-check/check.mjs); every decoded value must equal the value the writer serialized.

Fails (never skips) when node or tools/mcap-check/node_modules is missing: run tools/setup.sh.
"""
import argparse
import json
import math
import os
import subprocess
import sys


def fail(msg):
    print(f"mcap.conformance_node: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def same(expected, got, where):
    if isinstance(expected, dict):
        if not isinstance(got, dict):
            fail(f"{where}: expected an object, got {got!r}")
        if set(expected) != set(got):
            fail(f"{where}: fields {sorted(got)} differ from {sorted(expected)}")
        for k in expected:
            same(expected[k], got[k], f"{where}.{k}")
    elif isinstance(expected, list):
        if not isinstance(got, list) or len(got) != len(expected):
            fail(f"{where}: expected {len(expected)} elements, got {got!r}")
        for i, (e, g) in enumerate(zip(expected, got)):
            same(e, g, f"{where}[{i}]")
    elif isinstance(expected, bool) or isinstance(got, bool):
        if expected is not got:
            fail(f"{where}: expected {expected!r}, got {got!r}")
    elif isinstance(expected, float) or isinstance(got, float):
        # Exact: doubles and float32 values widened to double survive JSON round trips.
        if not isinstance(got, (int, float)) or float(got) != float(expected) or math.isnan(float(got)):
            fail(f"{where}: expected {expected!r}, got {got!r}")
    elif expected != got:
        fail(f"{where}: expected {expected!r}, got {got!r}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True)
    ap.add_argument("--writer", required=True)
    ap.add_argument("--checker", required=True, help="tools/mcap-check directory")
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()

    if a.node.endswith("NOTFOUND") or a.node == "NODE-NOT-FOUND" or not os.path.exists(a.node):
        fail("node was not found when CMake configured; run tools/setup.sh (installs nodejs, npm "
             "and the checker's npm packages), then re-run cmake")
    if not os.path.isdir(os.path.join(a.checker, "node_modules", "@mcap", "core")):
        fail(f"{a.checker}/node_modules is missing; run tools/setup.sh "
             "(it runs npm ci --prefix tools/mcap-check)")

    os.makedirs(a.workdir, exist_ok=True)
    w = subprocess.run([a.writer, a.workdir], capture_output=True, text=True)
    if w.returncode != 0:
        fail(f"mcap_conformance_writer exited {w.returncode}: {w.stderr.strip()}")
    with open(os.path.join(a.workdir, "expected.json")) as f:
        expected = json.load(f)["files"]

    check = os.path.join(a.checker, "check.mjs")
    total = 0
    for entry in expected:
        path = os.path.join(a.workdir, entry["file"])
        r = subprocess.run([a.node, check, path], capture_output=True, text=True)
        if r.returncode != 0:
            fail(f"check.mjs rejected {entry['file']} (exit {r.returncode}): {r.stderr.strip()}")
        lines = [json.loads(l) for l in r.stdout.splitlines() if l.strip()]
        if not lines or "summary" not in lines[-1]:
            fail(f"{entry['file']}: no summary line from check.mjs")
        summary = lines[-1]["summary"]
        got = lines[:-1]
        want = entry["messages"]
        if summary["indexed"] != entry["indexed"]:
            fail(f"{entry['file']}: indexed={summary['indexed']}, expected {entry['indexed']}")
        if len(got) != len(want):
            fail(f"{entry['file']}: decoded {len(got)} messages, wrote {len(want)}")
        for i, (e, g) in enumerate(zip(want, got)):
            where = f"{entry['file']} message {i}"
            for k in ("topic", "sequence", "logTime", "publishTime"):
                same(e[k], g[k], f"{where}.{k}")
            same(e["message"], g["message"], f"{where}.message")
        stats = summary["statistics"]
        if stats is None or int(stats["messageCount"]) != len(want):
            fail(f"{entry['file']}: Statistics {stats}")
        total += len(want)
        print(f"ok {entry['file']}: {len(want)} messages, {summary['chunks']} chunks, "
              f"indexed={summary['indexed']}")
    print(f"mcap.conformance_node: {len(expected)} files, {total} messages decoded and equal")


if __name__ == "__main__":
    main()
