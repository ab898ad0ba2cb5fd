#!/usr/bin/env python3
"""`singularis plant` end to end: the CSV's shape and physics, and bad input (one line, exit 2,
no output file)."""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
import tempfile

exe = sys.argv[1]
cli = CliCheck(exe, "plant", "cli.plant")
check, run = cli.check, cli.run


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


tmp = tempfile.mkdtemp()
q0 = [0.1, 0.6, -1.4, 0.2, 0.7, -0.3]
q0s = ",".join(repr(x) for x in q0)

# Gravity torque: the arm holds still; every step is a row, the initial state first.
out = os.path.join(tmp, "gravity.csv")
r = run("--q0", q0s, "--duration", "0.5", "--torque", "gravity", "--friction", "off", "--csv", out)
check(r.returncode == 0, "gravity run exit %d: %s" % (r.returncode, r.stderr))
header, rows = read(out)
check(header == ["t"] + ["q%d" % i for i in range(1, 7)] + ["qd%d" % i for i in range(1, 7)], "header %r" % header)
check(len(rows) == 501, "rows %d, expected 501" % len(rows))
check(rows[0] == [0.0] + q0 + [0.0] * 6, "first row is the initial state: %r" % rows[0])
check(abs(rows[-1][0] - 0.5) < 1e-12, "last t %r" % rows[-1][0])
check(all(abs(b[0] - a[0] - 1e-3) < 1e-12 for a, b in zip(rows, rows[1:])), "t advances by dt")
drift = max(abs(x - y) for x, y in zip(rows[-1][1:7], q0))
check(drift < 1e-6, "gravity compensation drift %g" % drift)

# Zero torque, friction off: the arm falls (joint 2 moves, with the sign gravity gives it).
out = os.path.join(tmp, "fall.csv")
r = run("--q0", q0s, "--qd0", "0,0,0,0,0,0", "--duration", "0.2", "--dt", "0.0005", "--torque", "zero",
        "--friction", "off", "--limits", "off", "--csv", out)
check(r.returncode == 0, "fall run exit %d: %s" % (r.returncode, r.stderr))
_, rows = read(out)
check(len(rows) == 401, "fall rows %d" % len(rows))
check(abs(rows[-1][2] - q0[1]) > 1e-2, "joint 2 falls under zero torque")
check(all(math.isfinite(x) for row in rows for x in row), "finite values")

# Bad input: one line on stderr naming the option, exit code 2, no output file (not even partial).
bad_out = os.path.join(tmp, "bad.csv")
for args, needle in [
    (["--q0", "0,1,2", "--duration", "1"], "--q0: expected 6 comma-separated numbers, got 3"),
    (["--q0", "0,0.5,-1,0,0.5,nan", "--duration", "1"], "--q0: value 6 is not a finite number"),
    (["--q0", q0s, "--qd0", "1,2", "--duration", "1"], "--qd0: expected 6"),
    (["--q0", q0s, "--duration", "0"], "--duration: expected a number of seconds > 0"),
    (["--q0", q0s, "--duration", "1s"], "--duration: expected a finite number, got '1s'"),
    (["--q0", q0s, "--duration", "inf"], "--duration: expected a finite number"),
    (["--q0", q0s, "--duration", "1", "--dt", "-1e-3"], "--dt: expected a step"),
    (["--q0", q0s, "--duration", "1", "--torque", "pd"], "--torque: expected zero|gravity, got 'pd'"),
    (["--q0", q0s, "--duration", "1", "--friction", "yes"], "--friction: expected on|off, got 'yes'"),
    (["--q0", q0s, "--duration", "1", "--limits", "1"], "--limits: expected on|off"),
    (["--q0", "0,5,0,0,0,0", "--duration", "1"], "--q0: value 2"),
    (["--q0", q0s, "--duration", "1", "--urdf", "/nonexistent.urdf"], "--urdf: /nonexistent.urdf: cannot open"),
    (["--q0", q0s, "--duration", "1", "--speed", "3"], "unknown option --speed"),
    (["--duration", "1"], "option --q0 is required"),
    # The CSV's size is bounded before the run: 1e7 rows of up to 325 bytes is more than 1 GiB.
    (["--q0", q0s, "--duration", "100", "--dt", "1e-5"],
     "--duration/--dt: 100 s at dt 1e-05 s is 10000001 rows of up to 325 bytes (3.25 GB), more than the 1 GiB"),
]:
    r = run(*(args + ["--csv", bad_out]))
    lines = r.stderr.strip().splitlines()
    check(r.returncode == 2, "%r: exit code %d" % (args, r.returncode))
    check(len(lines) == 1 and needle in lines[0], "%r: stderr %r lacks %r" % (args, r.stderr, needle))
    check(not os.path.exists(bad_out), "%r left an output file" % args)
r = run("--q0", q0s, "--duration", "1")
check(r.returncode == 2 and "--csv is required" in r.stderr, "missing --csv")
r = run("--q0", q0s, "--duration", "1", "--csv", os.path.join(tmp, "no", "such", "dir.csv"))
check(r.returncode == 2 and r.stderr.count("\n") == 1 and "does not exist" in r.stderr and "--csv" in r.stderr,
      "unwritable --csv: %r" % r.stderr)
check([f for f in os.listdir(tmp) if "partial" in f] == [], "temporary files left behind")

# Stopped by SIGTERM (or Ctrl-C) in the middle of a long run: no CSV, no temporary file.
import signal
import subprocess
import time
long_out = os.path.join(tmp, "long.csv")
p = subprocess.Popen([exe, "plant", "--q0", q0s, "--duration", "300", "--csv", long_out],
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
time.sleep(1.0)
check(p.poll() is None, "the long run ended within 1 s")
partial = [f for f in os.listdir(tmp) if f.startswith("long.csv.partial-")]
check(len(partial) == 1, "the run writes one temporary file while it runs: %r" % os.listdir(tmp))
p.send_signal(signal.SIGTERM)
out, err = p.communicate(timeout=30)
check(p.returncode != 0 and "stopped by SIGTERM" in err and err.count("\n") == 1, "SIGTERM: exit %d, %r" % (p.returncode, err))
check([f for f in os.listdir(tmp) if f.startswith("long.csv")] == [], "a stopped run left %r" % os.listdir(tmp))

# A URDF the plant cannot simulate (no inertia on a moving link) is refused naming the link.
urdf = os.path.join(tmp, "noinertia.urdf")
with open(urdf, "w") as f:
    f.write("""<robot name="x"><link name="base"/><link name="arm"/>
<joint name="j1" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint></robot>""")
r = run("--q0", "0", "--duration", "0.1", "--urdf", urdf, "--csv", bad_out)
check(r.returncode == 2 and "link 'arm'" in r.stderr and r.stderr.count("\n") == 1, "no-inertia URDF: %r" % r.stderr)
check(not os.path.exists(bad_out), "no-inertia URDF left an output file")

cli.finish()
