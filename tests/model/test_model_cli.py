#!/usr/bin/env python3
"""`singularis model` end to end: JSON keys and values at qn (reference sheet), and bad input."""
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
import tempfile

exe = sys.argv[1]
CORPUS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bad_urdf")
NEGATIVE_MASS = os.path.join(CORPUS, "negative_mass.urdf")
REVERSED = os.path.join(CORPUS, "limits_reversed.urdf")
cli = CliCheck(exe, "model", "cli.model")
check, run = cli.check, cli.run


qn = "0,%r,%r,0,%r,0" % (math.pi / 4, math.pi, math.pi / 4)
r = run("--q", qn, "--qd", "1,1,1,1,1,1", "--qdd", "1,1,1,1,1,1", "--json")
check(r.returncode == 0, "model --json exit code %d: %s" % (r.returncode, r.stderr))
j = json.loads(r.stdout)
for key in ["q", "qd", "flange", "jacobian", "det_jacobian", "singularity_factors", "singular_values",
            "mass_matrix", "gravity", "coriolis", "friction", "inverse_dynamics", "op_space_inertia"]:
    check(key in j, "missing key " + key)
check(set(j["flange"]) >= {"position", "rotation"}, "flange keys")
check(len(j["jacobian"]) == 6 and all(len(row) == 6 for row in j["jacobian"]), "jacobian is 6x6")
check(len(j["flange"]["rotation"]) == 3, "rotation 3x3")
pos = j["flange"]["position"]
for got, ref in zip(pos, [0.5963, -0.15005, -0.01435]):
    check(abs(got - ref) < 1e-4, "flange position %r vs %r" % (got, ref))
for got, ref in zip(j["gravity"], [0, 31.6399, 6.0351, 0, 0.0283, 0]):
    check(abs(got - ref) < 1e-4, "gravity %r vs %r" % (got, ref))
rne = [a - b for a, b in zip(j["inverse_dynamics"], j["friction"])]
for got, ref in zip(rne, [32.4952, 60.867, 17.7436, 1.45452, 1.29911, 0.713781]):
    check(abs(got - ref) < 1e-3, "rne with friction %r vs %r" % (got, ref))
check(abs(abs(j["det_jacobian"]) - 0.0786) < 1e-4, "det J")
f = j["singularity_factors"]
check(abs(0.4318 * f["wrist"] * f["elbow"] * f["shoulder"] - j["det_jacobian"]) < 1e-12, "det = a2 * product of factors")
sv = j["singular_values"]
check(all(sv[i] >= sv[i + 1] for i in range(5)), "singular values descending")
for i, ref in enumerate([17.2954, 12.1909, 13.3348, 0.1941, 0.1713, 0.5791]):
    check(abs(j["op_space_inertia"][i][i] - ref) < 1e-4, "Lambda diagonal %d" % i)

# Text mode prints the same quantities readably.
t = run("--q", qn)
check(t.returncode == 0 and "mass_matrix:" in t.stdout and "gravity:" in t.stdout, "text output")

# Bad input: one line on stderr, exit code 2, nothing on stdout.
with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as bad:
    bad.write("<robot name='x'><link name='a'>\n")
for args, needle in [
    (["--q", "0,1,2"], "--q: expected 6 comma-separated numbers, got 3"),
    (["--q", "0,0,0,0,0,nan"], "--q: value 6 is not a finite number"),
    (["--q", "0,0,0,0,0,zero"], "not a finite number: 'zero'"),
    (["--q", "0,0,0,0,0,0", "--qd", "1,2"], "--qd: expected 6"),
    (["--q", "0,0,0,0,0,0", "--urdf", "/nonexistent.urdf"], "/nonexistent.urdf: cannot open URDF file"),
    (["--q", "0,0,0,0,0,0", "--urdf", bad.name], bad.name + ":1: malformed XML"),
    (["--q", "0,0,0,0,0,0", "--bogus", "1"], "unknown option --bogus"),
    # A physically impossible robot (the URDF corpus of the model library): the file, line, link,
    # field and value.
    (["--q", "0", "--urdf", NEGATIVE_MASS], NEGATIVE_MASS + ":9: link 'upper': <mass> value -2: expected a finite number > 0 kg"),
    (["--q", "0", "--urdf", REVERSED], REVERSED + ":18: joint 'shoulder': <limit> lower 1 > upper -1: expected lower <= upper"),
    (["--json"], "option --q is required"),
]:
    r = run(*args)
    lines = r.stderr.strip().splitlines()
    check(r.returncode == 2, "%s: exit code %d" % (args, r.returncode))
    check(r.stdout == "", "%s: printed partial output" % args)
    check(len(lines) == 1 and needle in lines[0], "%s: stderr %r lacks %r" % (args, r.stderr, needle))

cli.finish()
