#!/usr/bin/env python3
"""`singularis sim` end to end: one run's CSV and JSON, determinism, compare, and bad input."""
import csv
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
import tempfile

exe = sys.argv[1]
cli = CliCheck(exe, "sim", "cli.sim")
check, run = cli.check, cli.run


# The shipped scenarios, as the error message lists them (sorted names of deploy/scenarios/*.xml).
SHIPPED = sorted(f[:-4] for f in os.listdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                                          "deploy", "scenarios")) if f.endswith(".xml"))

KEYS = ["scenario", "controller", "nominal_duration_s", "time_to_goal_s", "final_position_error_mm",
        "max_position_error_mm", "rms_position_error_mm", "max_orientation_error_deg", "rms_error_inside_mm",
        "max_torque_jump", "max_torque_jump_at_exit", "torque_jump_noise_floor", "torque_steps", "boundary_crossings",
        "time_inside_s", "jerk_integral",
        "peak_torque_ratio", "saturated_cycles", "peak_joint_speed"]

with tempfile.TemporaryDirectory() as tmp:
    csv_path, json_path = os.path.join(tmp, "run.csv"), os.path.join(tmp, "run.json")
    r = run("--scenario", "wrist-crossing", "--controller", "paper", "--csv", csv_path, "--json", json_path)
    check(r.returncode == 0, "sim exit code %d: %s" % (r.returncode, r.stderr))
    j = json.load(open(json_path))
    check(list(j.keys()) == KEYS, "metrics keys %s" % list(j.keys()))
    check(j["scenario"] == "wrist-crossing" and j["controller"] == "paper", "names")
    check(json.loads(r.stdout) == j, "stdout is the JSON")
    rows = list(csv.DictReader(open(csv_path)))
    check(len(rows) == 6500, "6.5 s at 1 kHz: %d rows" % len(rows))
    for col in ["t", "q1", "qd6", "tau3", "qm1", "qdm6", "x", "xd", "ex", "eoz", "s_wrist", "s_elbow", "s_shoulder", "in_wrist", "removed"]:
        check(col in rows[0], "CSV column " + col)
    check(any(row["in_wrist"] == "1" for row in rows), "the wrist region is crossed")
    # Determinism: the same run again gives the same metrics, bit for bit.
    again = run("--scenario", "wrist-crossing", "--controller", "paper")
    check(again.stdout == r.stdout, "two runs differ")
    # What the controllers saw is not the truth: quantised angles, an estimated rate.
    check(any(row["q1"] != row["qm1"] for row in rows), "measured q1 equals the true q1 in every row")
    check(any(row["qd3"] != row["qdm3"] for row in rows), "estimated qd3 equals the true qd3 in every row")
    # --ideal: the frictionless plant measured exactly (the idealisation, named, for comparison).
    ideal_csv = os.path.join(tmp, "ideal.csv")
    r = run("--scenario", "wrist-crossing", "--controller", "paper", "--ideal", "--csv", ideal_csv)
    check(r.returncode == 0, "--ideal: %s" % r.stderr)
    rows = list(csv.DictReader(open(ideal_csv)))
    check(all(row["q1"] == row["qm1"] and row["qd3"] == row["qdm3"] for row in rows), "--ideal measures exactly")
    check(json.loads(r.stdout) != j, "--ideal gives the realistic run's metrics")
    # The other conditions run and change the run; --payload 1 moves the path, and the disturbance
    # observer (the default friction handling) still reaches the goal; with the old compensation
    # (--friction-handling intent, no integral action) the wrist crossing misses it.
    base = json.loads(run("--scenario", "wrist-crossing", "--controller", "paper").stdout)
    for extra in (["--friction", "off"], ["--friction-compensation", "off"], ["--velocity", "difference"],
                  ["--velocity", "exact"], ["--encoder-counts", "0"], ["--noise", "1", "--seed", "3"],
                  ["--s0-scale", "1.5"], ["--friction-handling", "intent"], ["--friction-set", "observer_bandwidth=10"]):
        r = run("--scenario", "wrist-crossing", "--controller", "paper", *extra)
        check(r.returncode == 0 and json.loads(r.stdout) != base, "%s: exit %d, unchanged or failed" % (extra, r.returncode))
    r = run("--scenario", "wrist-crossing", "--controller", "paper", "--payload", "1")
    m = json.loads(r.stdout) if r.returncode == 0 else {}
    check(m.get("time_to_goal_s") is not None and m != base, "--payload 1: exit %d, unchanged or short of the goal" % r.returncode)
    r = run("--scenario", "wrist-crossing", "--controller", "paper", "--payload", "1", "--friction-handling", "intent")
    check(r.returncode == 0 and json.loads(r.stdout)["time_to_goal_s"] is None,
          "--payload 1 --friction-handling intent still reaches the goal")
    # A scenario file given by path.
    shipped = os.path.join(os.path.dirname(__file__), "..", "..", "deploy", "scenarios", "wrist-hold.xml")
    r = run("--scenario", shipped, "--controller", "osc")
    check(r.returncode == 0 and json.loads(r.stdout)["scenario"] == "wrist-hold", "scenario by path")
    # Compare writes Markdown and JSON for the chosen subset.
    md, js = os.path.join(tmp, "t.md"), os.path.join(tmp, "t.json")
    r = run("--compare", "--scenarios", "wrist-hold", "--controllers", "osc,paper", "--markdown", md, "--json", js)
    check(r.returncode == 0, "compare: %s" % r.stderr)
    check(len(json.load(open(js))) == 2, "compare JSON has one entry per run")
    check(open(md).read().count("| wrist-hold |") == 2, "compare table rows")

    # Bad input: one line, exit 2, the valid names listed, no file left behind.
    bad_csv = os.path.join(tmp, "bad.csv")
    for args, needle in [
        (["--scenario", "nope", "--controller", "paper"], "unknown scenario 'nope' (valid: " + ", ".join(SHIPPED) + ", or a file path)"),
        (["--scenario", "wrist-hold", "--controller", "pid", "--csv", bad_csv], "unknown controller 'pid' (valid: osc, dls, reduced, reduced-null, paper, blend, paper+band, paper+slide, paper+servo, paper+anchor)"),
        (["--scenario", "wrist-hold", "--controller", "paper", "--velocity", "tacho"], "--velocity"),
        (["--scenario", "wrist-hold", "--controller", "paper", "--friction", "maybe"], "--friction"),
        (["--scenario", "wrist-hold", "--controller", "paper", "--noise", "-1"], "--noise: expected counts (standard deviation) in [0, 1000], got '-1'"),
        (["--compare", "--scenarios", ""], "--scenarios: expected A,B, got an empty value"),
        (["--compare", "--scenarios", ","], "--scenarios: empty scenario name in ','"),
        (["--compare", "--scenarios", "wrist-hold,,wrist-hold"], "--scenarios: empty scenario name in 'wrist-hold,,wrist-hold'"),
        (["--compare", "--scenarios", "wrist-hold", "--controllers", ""], "--controllers: expected X,Y, got an empty value"),
        (["--compare", "--scenarios", "wrist-hold", "--controllers", "paper,"], "--controllers: empty controller name in 'paper,'"),
        (["--controller", "paper"], "option --scenario is required"),
        (["--scenario", "/nonexistent.xml", "--controller", "paper"], "/nonexistent.xml: cannot open scenario file"),
    ]:
        r = run(*args)
        lines = r.stderr.strip().splitlines()
        check(r.returncode == 2, "%s: exit %d" % (args, r.returncode))
        check(len(lines) == 1 and needle in lines[0], "%s: stderr %r lacks %r" % (args, r.stderr, needle))
    check(not os.path.exists(bad_csv), "a refused run wrote its CSV")
    bad = os.path.join(tmp, "bad.xml")
    with open(bad, "w") as f:
        f.write("<scenario name='x'>\n<initial q='0 0.7 -2.6 0 0.8 0'/>\n<move position='2 0 0'/>\n</scenario>\n")
    r = run("--scenario", bad, "--controller", "paper")
    check(r.returncode == 2 and (bad + ":3: <move>: missing attribute 'duration'") in r.stderr, "bad file: %r" % r.stderr)

cli.finish()
