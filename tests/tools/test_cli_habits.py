#!/usr/bin/env python3
"""CLI habits and installed deployments by name (docs/introspection.md, "Command-line habits").

  test_cli_habits.py EXE SOURCE_DIR PROBE_PLUGIN_DIR MODE DOMAIN

files   outputs refuse an existing file without --overwrite (record -o, sim --json, deploy
        --metrics, analyze --csv, topic hz --times), one line naming the option, the file left as it
        was; with --overwrite it is replaced. A shipped deployment by name (validate, deploy); an
        unknown name lists the shipped ones in one line; a copy of a shipped deployment made
        elsewhere validates and runs (profiles and scenario from the installation's deploy
        directory); a copy naming a profile file that exists nowhere gives one error line; the
        scenario parameter as a bare name; describe with no --plugin lists the shipped plugin's
        component types (the same as describe --plugin singularis_components).
live    with SINGULARIS_DOMAIN_ID set (and no --domain), deploy by name runs on that domain and
        topic list, param get and completion of topic names see it there; a bad value of the
        variable is one line naming it; param get gives the file's and the default values, checked
        against the running deployment's status topic; replay plays with no reader and exits 0,
        --wait-for-readers waits (and fails naming the readers), --loop --rate replays the file
        again and again until Ctrl-C.
duration a realtime deployment whose only component reacts to data that never comes ends when
        --duration (wall-clock) is up.
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402

exe, source, probe_dir, mode, domain = sys.argv[1:6]
domain = int(domain)
cli = CliCheck(exe, "deploy", "cli.habits_" + mode)
check = cli.check
env = {k: v for k, v in os.environ.items() if not k.startswith("SINGULARIS_")}
deploy_dir = os.path.join(source, "deploy")


def run(*args, extra_env=None, timeout=180, cwd=None):
    e = dict(env, **(extra_env or {}))
    return subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout, env=e, cwd=cwd)


def one_line(r):
    return len(r.stderr.strip().splitlines()) == 1


tmp = tempfile.mkdtemp(prefix="singularis-habits-")
try:
    if mode == "files":
        existing = os.path.join(tmp, "existing")
        for argv, option in ((["record", "-o", existing, "--domain", str(domain)], "-o"),
                             (["sim", "--scenario", "wrist-crossing", "--controller", "paper", "--json", existing], "--json"),
                             (["deploy", "wrist-crossing", "--domain", str(domain), "--duration", "0.1", "--metrics", existing],
                              "--metrics"),
                             (["analyze", os.path.join(tmp, "none.mcap"), "--csv", existing], "--csv"),
                             (["topic", "hz", "joint_state", "--domain", str(domain), "--times", existing], "--times")):
            with open(existing, "w") as f:
                f.write("keep me\n")
            r = run(*argv)
            check(r.returncode == 2 and one_line(r) and option + " " + existing in r.stderr and "--overwrite" in r.stderr,
                  "%s over an existing file: exit %d %r" % (" ".join(argv[:2]), r.returncode, r.stderr))
            check(open(existing).read() == "keep me\n", "%s changed the existing file" % argv[0])
        r = run("sim", "--scenario", "wrist-crossing", "--controller", "paper", "--json", existing, "--overwrite")
        check(r.returncode == 0 and json.load(open(existing))["controller"] == "paper",
              "sim --json EXISTING --overwrite: %d %s" % (r.returncode, r.stderr[-500:]))

        # Shipped deployments by name.
        r = run("validate", "wrist-crossing")
        check(r.returncode == 0 and "ok" in r.stdout, "validate wrist-crossing: %d %r" % (r.returncode, r.stderr))
        r = run("validate", "no-such-deployment")
        shipped = sorted(f[:-4] for f in os.listdir(deploy_dir) if f.endswith(".xml"))
        check(r.returncode == 2 and one_line(r) and all(n in r.stderr for n in shipped),
              "an unknown deployment name: %d %r" % (r.returncode, r.stderr))
        metrics = os.path.join(tmp, "by-name.json")
        r = run("deploy", "wrist-crossing", "--domain", str(domain), "--duration", "0.3", "--metrics", metrics, "--quiet")
        check(r.returncode == 0 and json.load(open(metrics))["scenario"] == "wrist-crossing",
              "deploy wrist-crossing by name: %d %s" % (r.returncode, r.stderr[-800:]))

        # A copy made elsewhere: its relative profile and scenario paths come from the installation.
        text = open(os.path.join(deploy_dir, "wrist-crossing.xml")).read()
        mine = os.path.join(tmp, "mine")
        os.makedirs(mine)
        copy = os.path.join(mine, "my-crossing.xml")
        open(copy, "w").write(text)
        r = run("validate", copy)
        check(r.returncode == 0, "a copy elsewhere: %d %s" % (r.returncode, r.stderr[-1500:]))
        metrics = os.path.join(tmp, "copy.json")
        r = run("deploy", copy, "--domain", str(domain), "--duration", "0.3", "--metrics", metrics, "--quiet")
        check(r.returncode == 0 and os.path.exists(metrics), "deploy of the copy: %d %s" % (r.returncode, r.stderr[-800:]))
        missing = os.path.join(mine, "missing.xml")
        open(missing, "w").write(text.replace("profiles/singularis-qos.xml", "profiles/no-such-qos.xml"))
        r = run("validate", missing)
        errors = [l for l in r.stderr.splitlines() if ": error: " in l]
        check(r.returncode == 2 and len(errors) == 1 and "no-such-qos.xml" in errors[0],
              "a missing profile file: %d error lines (one per cause expected): %s" % (len(errors), r.stderr[-2000:]))
        named = os.path.join(mine, "named.xml")
        open(named, "w").write(text.replace('value="scenarios/wrist-crossing.xml"', 'value="wrist-crossing"'))
        check('value="wrist-crossing"' in open(named).read(), "the shipped file names its scenario differently")
        metrics = os.path.join(tmp, "named.json")
        r = run("deploy", named, "--domain", str(domain), "--duration", "0.3", "--metrics", metrics, "--quiet")
        check(r.returncode == 0 and json.load(open(metrics))["scenario"] == "wrist-crossing",
              "the scenario parameter as a bare name: %d %s" % (r.returncode, r.stderr[-1500:]))

        # describe with no --plugin: every installed plugin (here the shipped one).
        alone, named_plugin = run("describe", "--json"), run("describe", "--json", "--plugin", "singularis_components")
        check(alone.returncode == 0 and named_plugin.returncode == 0, "describe: %s %s" % (alone.stderr, named_plugin.stderr))
        types = sorted(t["type"] for t in json.loads(alone.stdout)["component_types"]) if alone.returncode == 0 else []
        check("osc_controller" in types and "ode_plant" in types, "describe alone lists %r" % types)
        check(alone.stdout == named_plugin.stdout, "describe alone differs from describe --plugin singularis_components")

    elif mode == "live":
        dom = {"SINGULARIS_DOMAIN_ID": str(domain)}
        rec = os.path.join(tmp, "run.mcap")
        # The shipped wrist crossing by name, holding the arm after its scenario until stopped.
        dep = subprocess.Popen([exe, "deploy", "wrist-crossing", "--set", "plant.duration=36000", "--quiet"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(env, **dom))
        e = run("topic", "echo", "joint_state", "--count", "1", "--wait", "60", extra_env=dom)
        check(e.returncode == 0 and '"stamp"' in e.stdout, "topic echo on $SINGULARIS_DOMAIN_ID: %d %s" % (e.returncode, e.stderr))
        l = run("topic", "list", "--json", "--wait", "5", extra_env=dom)  # (discovery on a loaded machine)
        names = [t["topic"] for t in json.loads(l.stdout)["topics"]] if l.returncode == 0 else []
        check(json.loads(l.stdout)["domain"] == domain and "joint_state" in names and "torque" in names,
              "topic list on $SINGULARIS_DOMAIN_ID=%d: %r" % (domain, names))
        bad = run("topic", "list", extra_env={"SINGULARIS_DOMAIN_ID": "12x"})
        check(bad.returncode == 2 and one_line(bad) and "SINGULARIS_DOMAIN_ID" in bad.stderr and "12x" in bad.stderr,
              "a bad SINGULARIS_DOMAIN_ID: %d %r" % (bad.returncode, bad.stderr))
        # --domain wins over the variable: nothing of the run on another domain.
        other = run("topic", "list", "--json", "--domain", str(domain + 1), "--wait", "1", extra_env=dom)
        check(other.returncode == 0 and "joint_state" not in other.stdout, "--domain does not win over the variable")
        # Completion of topic names, from the domain of the line.
        for _ in range(5):  # (1 s of discovery each: a loaded machine may need more)
            comp = run("completion", "names", "topics", extra_env=dom)
            if "joint_state" in comp.stdout.split():
                break
        check("joint_state" in comp.stdout.split(), "completion names topics: %r" % comp.stdout)
        # param get: the file's value and a default, the component seen running on the status topic.
        p = run("param", "get", "controller", "--deployment", "wrist-crossing", "--json", extra_env=dom)
        check(p.returncode == 0, "param get: %d %s" % (p.returncode, p.stderr))
        if p.returncode == 0:
            j = json.loads(p.stdout)
            params = {x["name"]: x for x in j["parameters"]}
            described = json.loads(run("describe", "osc_controller", "--json").stdout)["component_types"][0]["parameters"]
            defaults = {x["name"]: x["default"] for x in described}
            check(j["running"] is True and j["state"].startswith("active"), "param get: not running: %r" % j)
            check(params.get("law", {}).get("value") == "paper" and "wrist-crossing.xml" in params["law"]["from"],
                  "param get controller: law %r" % params.get("law"))
            unset = [n for n in params if n not in ("law", "scenario", "urdf")]
            check(unset and all(params[n]["value"] == defaults[n] and params[n]["from"] == "default" for n in unset),
                  "param get: defaults differ from describe's: %r" % {n: params[n]["value"] for n in unset})
        p = run("param", "get", "controller.law", "--deployment", "wrist-crossing", extra_env=dom)
        check(p.returncode == 0 and re.search(r"^  law = paper ", p.stdout, re.M) and p.stdout.count(" = ") == 1,
              "param get controller.law: %r" % p.stdout)
        p = run("param", "get", "controller.nope", "--deployment", "wrist-crossing", extra_env=dom)
        check(p.returncode == 2 and one_line(p) and "law" in p.stderr, "param get of a parameter it lacks: %r" % p.stderr)
        dep.send_signal(signal.SIGINT)
        dep.communicate(timeout=60)
        p = run("param", "get", "controller.law", "--deployment", "wrist-crossing", "--wait", "1", extra_env=dom)
        check(p.returncode == 1 and "not running" in p.stdout + p.stderr, "param get with nothing running: %d %r"
              % (p.returncode, p.stderr))
        # A short recording, then replay: without readers, waiting for them, in a loop.
        r = run("deploy", "wrist-crossing", "--duration", "0.5", "--record", rec, "--quiet", extra_env=dom)
        check(r.returncode == 0, "deploy --record: %d %s" % (r.returncode, r.stderr[-800:]))
        n = json.loads(run("info", rec, "--json").stdout)["topics"]
        js = [t["count"] for t in n if t["topic"] == "joint_state"][0]
        t0 = time.time()
        r = run("replay", rec, "--topics", "joint_state", "--fast", extra_env=dom)
        check(r.returncode == 0 and "%d messages replayed" % js in r.stdout and time.time() - t0 < 20,
              "replay with no reader: %d %r %r" % (r.returncode, r.stdout, r.stderr))
        r = run("replay", rec, "--topics", "joint_state", "--wait-for-readers", "1", "--wait-timeout", "1", extra_env=dom)
        check(r.returncode == 1 and "0 of 1 readers" in r.stderr, "replay --wait-for-readers 1: %d %r" % (r.returncode, r.stderr))
        loop = subprocess.Popen([exe, "replay", rec, "--topics", "joint_state", "--loop", "--rate", "10"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(env, **dom))
        time.sleep(3.0)
        loop.send_signal(signal.SIGINT)
        out, err = loop.communicate(timeout=60)
        m = re.search(r"(\d+) messages replayed .*, (\d+) passes", out)
        check(loop.returncode == 0 and m and int(m.group(2)) >= 2 and int(m.group(1)) > js,
              "replay --loop --rate 10 for 3 s of a 0.5 s file: %r %r" % (out, err[-500:]))

    elif mode == "duration":
        check_xml = open(os.path.join(source, "tests", "plugin_types", "probe-check.xml")).read()
        xml = check_xml.replace('time_mode="lockstep"', 'time_mode="realtime"').replace(
            "../../deploy/profiles/singularis-qos.xml", os.path.join(deploy_dir, "profiles", "singularis-qos.xml"))
        path = os.path.join(tmp, "reactive.xml")
        open(path, "w").write(xml)
        t0 = time.time()
        r = run("deploy", path, "--domain", str(domain), "--duration", "1.5", extra_env={"SINGULARIS_PLUGIN_PATH": probe_dir},
                timeout=120)
        took = time.time() - t0
        check(r.returncode == 0 and "duration" in r.stderr, "a data-driven realtime deployment with --duration 1.5: exit %d "
              "after %.1f s: %s" % (r.returncode, took, r.stderr[-1500:]))
        check(took < 30, "it ended after %.1f s" % took)
    else:
        check(False, "unknown mode " + mode)
finally:
    shutil.rmtree(tmp, ignore_errors=True)
cli.finish()
