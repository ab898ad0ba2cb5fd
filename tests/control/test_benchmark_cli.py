#!/usr/bin/env python3
"""`singularis sim --family`: the held-out benchmark on a fixed test-seed subset (paths 0-9 of every
family, blend and paper). Checks that the output is well formed and that what the runner computes
agrees with a recomputation from its own per-path records, from the definitions in docs/method.md
(written again here, not taken from the C++ code):

  seed of path i   splitmix64(set_tag << 56 | family_id << 48 | i), set_tag train 1, test 2;
  failure          saturated_cycles > 0, or final_position_error_mm >= 1, or time_to_goal_s null,
                   or held_cycles > 0, or cycles < planned_cycles;
  clean            worst step <= 3 x floor;
  percentiles      nearest rank.

Also: tools/plot_benchmark.py draws from the JSON, --jobs 1 gives the same records as --jobs 2, a
path written with --write-scenario runs to the same metrics, and bad input is refused with exit
status 2. (Distributional claims on this subset
are item 6 of issue 21: they go in tests/control/test_claims.cpp through the C++ runBenchmark.)
"""
import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402

exe = sys.argv[1]
cli = CliCheck(exe, "sim", "cli.benchmark")
check, run = cli.check, cli.run

FAMILIES = {"puma-wrist": 1, "puma-elbow": 2, "puma-shoulder": 3, "ur5e-wrist": 4, "ur5e-elbow": 5, "ur5e-shoulder": 6}
LAWS = ["blend", "paper"]
PATHS = 10
M64 = (1 << 64) - 1


def splitmix64(x):
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & M64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & M64
    return x ^ (x >> 31)


def seed(set_tag, family_id, index):
    return splitmix64((set_tag << 56) | (family_id << 48) | index)


def nearest_rank(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, max(0, math.ceil(q * len(v)) - 1))]


def fails(r):
    why = []
    if r["saturated_cycles"] > 0:
        why.append("saturated")
    if not r["final_position_error_mm"] < 1.0:
        why.append("final")
    if r["time_to_goal_s"] is None:
        why.append("stall")
    if r["held_cycles"] > 0 or r["cycles"] < r["planned_cycles"]:
        why.append("non_finite")
    return why


def close(a, b):
    return abs(a - b) <= 1e-12 * max(1.0, abs(b))


with tempfile.TemporaryDirectory() as tmp:
    js, md = os.path.join(tmp, "b.json"), os.path.join(tmp, "b.md")
    r = run("--family", "all", "--set", "test", "--paths", str(PATHS), "--controllers", ",".join(LAWS),
            "--jobs", "2", "--json", js, "--markdown", md)
    check(r.returncode == 0, "benchmark exit %d: %s" % (r.returncode, r.stderr))
    if r.returncode == 0:
        b = json.load(open(js))
        table = open(md).read()
        check(table == r.stdout, "the Markdown file is not what was printed")
        check(b["set"] == "test" and b["paths"] == PATHS and b["controllers"] == LAWS, "header %r" % {k: b[k] for k in ("set", "paths", "controllers")})
        check(b["wall_seconds"] > 0 and b["jobs"] == 2, "wall time / jobs")
        check([f["family"] for f in b["families"]] == list(FAMILIES), "families %r" % [f["family"] for f in b["families"]])
        for fam in b["families"]:
            name = fam["family"]
            recs = fam["path_records"]
            check([p["index"] for p in recs] == list(range(PATHS)), name + ": path indices")
            for p in recs:
                check(int(p["seed"], 16) == seed(2, FAMILIES[name], p["index"]), "%s/%d: seed %s" % (name, p["index"], p["seed"]))
                check(p["attempts"] == len(p["rejected"]) + 1, "%s/%d: attempts" % (name, p["index"]))
                d = p["draw"]
                check(math.sqrt(sum(x * x for x in d["goal_offset_mm"])) <= 25.0 + 1e-9, "%s/%d: offset" % (name, p["index"]))
                check(2.0 <= d["duration_s"] <= 10.0 and 0.0 <= d["payload_kg"] <= 1.0 and 0.0 <= d["noise_counts"] <= 1.0,
                      "%s/%d: draw out of its ranges %r" % (name, p["index"], d))
                check(p["check"]["min_ratio"] <= 2.0 and p["check"]["inside"] == (p["check"]["min_ratio"] <= 1.0),
                      "%s/%d: check %r" % (name, p["index"], p["check"]))
                check(set(p["runs"]) == set(LAWS), "%s/%d: runs %r" % (name, p["index"], list(p["runs"])))
            gen = fam["generator"]
            check(gen["inside"] == sum(p["check"]["inside"] for p in recs) and gen["inside"] + gen["near"] == PATHS,
                  name + ": generator counts")
            check(gen["rejected"] == sum(len(p["rejected"]) for p in recs) == sum(gen["rejected_by_reason"].values()),
                  name + ": rejected counts")
            for law in LAWS:
                s = fam["summary"][law]
                runs = [p["runs"][law] for p in recs]
                why = [fails(x) for x in runs]
                failures = sum(1 for w in why if w)
                check(s["paths"] == PATHS and s["failures"] == failures, "%s/%s: failures %d, recomputed %d" % (name, law, s["failures"], failures))
                check(close(s["failure_rate"], failures / PATHS), "%s/%s: failure rate %r" % (name, law, s["failure_rate"]))
                for k in ("saturated", "final", "stall", "non_finite"):
                    check(s["failed_by"][k] == sum(1 for w in why if k in w), "%s/%s: failed_by %s" % (name, law, k))
                for x, w in zip(runs, why):
                    check(x["reasons"] == w and x["failed"] == bool(w), "%s/%s: reasons %r vs %r" % (name, law, x["reasons"], w))
                clean = sum(1 for x in runs if x["floor"] is not None and x["worst_step"]["value"] <= 3.0 * x["floor"])
                check(s["clean"] == clean, "%s/%s: clean %d, recomputed %d" % (name, law, s["clean"], clean))
                for key, values in (("final_position_error_mm", [x["final_position_error_mm"] for x in runs]),
                                    ("max_position_error_mm", [x["max_position_error_mm"] for x in runs]),
                                    ("worst_step", [x["worst_step"]["value"] for x in runs]),
                                    ("time_to_goal_s", [x["time_to_goal_s"] for x in runs if x["time_to_goal_s"] is not None])):
                    q = s[key]
                    check(q["n"] == len(values), "%s/%s: %s n" % (name, law, key))
                    if values:
                        for p_, qq in (("p50", 0.5), ("p95", 0.95)):
                            check(close(q[p_], nearest_rank(values, qq)), "%s/%s: %s %s %r vs %r" % (name, law, key, p_, q[p_], nearest_rank(values, qq)))
                        check(close(q["max"], max(values)), "%s/%s: %s max" % (name, law, key))
                worst = max(range(PATHS), key=lambda i: runs[i]["worst_step"]["value"])
                check(s["worst"]["path"] == recs[worst]["index"], "%s/%s: worst path" % (name, law))
                check(sum(s["worst_where"].values()) == PATHS, "%s/%s: worst_where" % (name, law))
                row = "| %s | %s %% (%d/%d) |" % (law, ("%.3g" % (100.0 * failures / PATHS)), failures, PATHS)
                check(row in table, "%s: the table has no row %r" % (name, row))
            check(("### %s (test paths 0–%d" % (name, PATHS - 1)) in table, name + ": no table heading")

        # tools/plot_benchmark.py draws a figure per family and the failure map, and its summary has a
        # row per law with the failure rate the JSON gives.
        figs, summary = os.path.join(tmp, "figs"), os.path.join(tmp, "summary.md")
        plot = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "plot_benchmark.py")
        rp = subprocess.run([sys.executable, plot, "--out", figs, "--summary", summary, js], capture_output=True, text=True)
        check(rp.returncode == 0, "plot_benchmark.py: %s" % rp.stderr)
        if rp.returncode == 0:
            for name in list(FAMILIES) + ["failures"]:
                png = os.path.join(figs, "benchmark-%s.png" % name)
                check(os.path.exists(png) and open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n", "no PNG " + png)
            text = open(summary).read()
            for fam in b["families"]:
                for law in LAWS:
                    row = "| %s | %.3g %% |" % (law, 100.0 * fam["summary"][law]["failure_rate"])
                    check(row in text, "summary: no row %r for %s" % (row, fam["family"]))
        rp = subprocess.run([sys.executable, plot, os.path.join(tmp, "b.md")], capture_output=True, text=True)
        check(rp.returncode == 2 and "not a benchmark JSON" in rp.stderr, "plot_benchmark.py on a Markdown file: %d %s" % (rp.returncode, rp.stderr))

        # --jobs 1 gives the same records; a written path runs to its record's metrics.
        one = os.path.join(tmp, "one.json")
        r1 = run("--family", "ur5e-elbow", "--paths", "2", "--first", "3", "--controllers", "blend,paper", "--jobs", "1", "--json", one)
        check(r1.returncode == 0, "--jobs 1: %s" % r1.stderr)
        if r1.returncode == 0:
            mine = json.load(open(one))["families"][0]["path_records"]
            theirs = [p for p in b["families"][4]["path_records"] if p["index"] in (3, 4)]
            check(mine == theirs, "--jobs 1 and --jobs 2 records differ")
        xml = os.path.join(tmp, "path.xml")
        r2 = run("--family", "puma-shoulder", "--first", "7", "--write-scenario", xml)
        check(r2.returncode == 0 and os.path.exists(xml), "--write-scenario: %s" % r2.stderr)
        r3 = run("--scenario", xml, "--controller", "paper")
        if r3.returncode == 0:
            m = json.loads(r3.stdout)
            rec = b["families"][2]["path_records"][7]["runs"]["paper"]
            check(m["final_position_error_mm"] == rec["final_position_error_mm"] and m["torque_steps"]["worst"] == rec["worst_step"]
                  and m["saturated_cycles"] == rec["saturated_cycles"], "the written path runs differently from its record")
        else:
            check(False, "the written scenario does not run: %s" % r3.stderr)

    # Bad input: exit 2, one line naming the problem, nothing written.
    bad = os.path.join(tmp, "bad.json")
    for args, needle in [(["--family", "puma-knee"], "unknown scenario family 'puma-knee' (valid: puma-wrist, puma-elbow, puma-shoulder, ur5e-wrist, ur5e-elbow, ur5e-shoulder) or all"),
                         (["--family", "puma-wrist", "--set", "validation"], "--set: expected train or test"),
                         (["--family", "puma-wrist", "--paths", "0"], "--paths: expected a whole number >= 1"),
                         (["--family", "puma-wrist", "--paths", "2.5"], "--paths: expected a whole number >= 1"),
                         (["--family", "puma-wrist", "--jobs", "0"], "--jobs: expected a whole number >= 1"),
                         (["--family", "puma-wrist", "--seed", "3"], "--seed does not apply"),
                         (["--family", "puma-wrist", "--controllers", "pid"], "unknown controller 'pid'"),
                         (["--family", "puma-wrist,ur5e-wrist", "--write-scenario", os.path.join(tmp, "one.xml")], "--write-scenario: give one --family"),
                         (["--scenario", "wrist-crossing", "--controller", "paper", "--paths", "3"], "--paths is an option of --family")]:
        r = run(*args, "--json", bad)
        check(r.returncode == 2, "%s: exit %d, expected 2" % (args, r.returncode))
        check(needle in r.stderr and len(r.stderr.strip().splitlines()) == 1, "%s: stderr %r, expected %r" % (args, r.stderr, needle))
        check(not os.path.exists(bad), "%s: left %s" % (args, bad))

cli.finish()
