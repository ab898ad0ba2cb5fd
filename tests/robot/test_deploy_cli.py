#!/usr/bin/env python3
"""`singularis deploy` end to end.

  test_deploy_cli.py EXE DEPLOY_DIR equivalence SCENARIO one|split DOMAIN
      the lockstep deployment's metrics JSON equals `singularis sim`'s for the same scenario and
      controller (every number to 1e-9 relative; they are in fact computed from the same doubles),
      and has the switch figures of a run without switches: cycles_without_command 0,
      cycles_with_two_commands 0, switches [] (counted by the plant, see docs/switching.md);
  test_deploy_cli.py EXE DEPLOY_DIR failures DOMAIN
      bad command lines, a component that fails to configure, a process killed with SIGKILL,
      Ctrl-C, --duration: each gives the promised exit status and names what failed.
"""
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import absolutise, close, copy_of  # noqa: E402

exe, deploy_dir, mode = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3]


if mode == "equivalence":
    scenario, layout, domain = sys.argv[4], sys.argv[5], sys.argv[6]
    cli = CliCheck(exe, "deploy", "deploy.equivalence.%s.%s" % (scenario, layout))
    check = cli.check
    with tempfile.TemporaryDirectory() as tmp:
        sim_json, dep_json = os.path.join(tmp, "sim.json"), os.path.join(tmp, "deploy.json")
        r = subprocess.run([exe, "sim", "--scenario", scenario, "--controller", "paper", "--json", sim_json],
                           capture_output=True, text=True)
        check(r.returncode == 0, "sim failed: %s" % r.stderr)
        f = os.path.join(deploy_dir, scenario + ("-split" if layout == "split" else "") + ".xml")
        r = cli.run(f, "--domain", domain, "--metrics", dep_json)
        check(r.returncode == 0, "deploy exit %d: %s" % (r.returncode, r.stderr))
        if r.returncode == 0:
            sim, dep = json.load(open(sim_json)), json.load(open(dep_json))
            # Every key of singularis sim, with its value; then the deployment's switch figures.
            switch_keys = {"cycles_without_command": 0, "cycles_with_two_commands": 0, "switches": []}
            diffs = close({k: v for k, v in dep.items() if k not in switch_keys}, sim)
            check(not diffs, "metrics differ from singularis sim: %s" % diffs)
            for k, want in switch_keys.items():
                check(k in dep and dep[k] == want, "%s: %r, expected %r" % (k, dep.get(k, "(missing)"), want))
                check(k not in sim, "singularis sim has %s too: compare it" % k)
            # The run crossed or entered a region: not a trivial comparison.
            check(sim["time_inside_s"] > 0.0, "the scenario never entered a region")
            # The metrics table is printed, the monitoring table too, and nothing was lost.
            check("| %s | paper |" % scenario in r.stdout, "no metrics table: %r" % r.stdout)
            check("gaps filled" not in r.stderr, "the metrics component missed cycles: %s" % r.stderr)
            for comp in ("plant", "kinematics", "regions", "trajectory", "controller", "metrics"):
                check(re.search(r"\b%s\s+(finished|active)\s+[1-9]\d*" % comp, r.stderr) is not None,
                      "no monitoring row for %s: %s" % (comp, r.stderr))
            check("commands_missing 0" in r.stderr, "the plant reports missing commands: %s" % r.stderr)
    cli.finish()

elif mode == "failures":
    domain = int(sys.argv[4])
    cli = CliCheck(exe, "deploy", "deploy.failures")
    check, run = cli.check, cli.run
    good = os.path.join(deploy_dir, "wrist-crossing.xml")
    text = absolutise(open(good).read(), deploy_dir)
    rt_split_path = os.path.join(deploy_dir, "wrist-crossing-realtime-split.xml")

    # Bad command lines: exit 2, one line, nothing started.
    for args, needle in [([good, "--process", "nope", "--domain", str(domain)], "no process 'nope'"),
                         ([good, "--duration", "-1"], "--duration"),
                         ([good, "--domain", "300"], "--domain"),
                         ([good, "--bogus"], "bogus"),
                         ([good, "--set", "plant"], "'plant': expected COMPONENT.PARAMETER=VALUE"),
                         ([good, "--set", "nobody.x=1"], "no component 'nobody' (its components: plant, kinematics"),
                         ([good, "--set", "plant.nope=1"], "component 'plant' (ode_plant) has no parameter 'nope'"),
                         ([good, "--set", "controller.law=nolaw"],
                          "component 'controller' parameter 'law': 'nolaw' is not one of"),
                         # checked by the component as the validator checks it (checkParameters)
                         ([good, "--set", "kinematics.offset=0 0"],
                          "component 'kinematics': parameter 'offset': expected three numbers \"x y z\", got '0 0'"),
                         ([], "expected one deployment file")]:
        r = run(*args)
        check(r.returncode == 2 and needle in r.stderr, "%s: exit %d, %r" % (args, r.returncode, r.stderr))

    with tempfile.TemporaryDirectory() as tmp:
        # A deployment without a metrics component cannot give --metrics.
        no_metrics = os.path.join(tmp, "no-metrics.xml")
        t = re.sub(r'    <component type="metrics".*?</component>\n', "", text, flags=re.S)
        check(t != text, "could not remove the metrics component")
        open(no_metrics, "w").write(t)
        r = run(no_metrics, "--metrics", os.path.join(tmp, "m.json"), "--domain", str(domain))
        check(r.returncode == 2 and "no component of %s declares the run's result file" % no_metrics in r.stderr,
              "no metrics component: exit %d, %r" % (r.returncode, r.stderr))

        # Two components that declare the run's result file: --metrics cannot choose, says which.
        two = os.path.join(tmp, "two-metrics.xml")
        m = re.search(r'    <component type="metrics".*?</component>\n', text, flags=re.S).group(0)
        open(two, "w").write(text.replace(m, m + m.replace('name="metrics"', 'name="metrics2"')))
        r = run(two, "--metrics", os.path.join(tmp, "m.json"), "--domain", str(domain))
        check(r.returncode == 2 and "2 components of %s declare the run's result file, expected one: 'metrics' "
              "(metrics, parameter 'file', process 'main'), 'metrics2'" % two in r.stderr,
              "two metrics components: exit %d, %r" % (r.returncode, r.stderr))
        check(not os.path.exists(os.path.join(tmp, "m.json")), "a metrics file was written by a refused run")

        # A scenario that does not exist: validation refuses it (as configure would), exit 2, nothing
        # started, no metrics file.
        bad = os.path.join(tmp, "bad-scenario.xml")
        t = text.replace('<param name="scenario" value="%s/scenarios/wrist-crossing.xml"/>' % deploy_dir,
                         '<param name="scenario" value="/no/such/scenario.xml"/>', 1)
        check(t != text, "bad-scenario case does not apply")
        open(bad, "w").write(t)
        m = os.path.join(tmp, "bad.json")
        r = run(bad, "--domain", str(domain), "--metrics", m)
        check(r.returncode == 2 and "deployment parameter 'scenario': /no/such/scenario.xml: cannot open scenario file"
              in r.stderr and "ended" not in r.stderr, "missing scenario: exit %d, %r" % (r.returncode, r.stderr[-800:]))
        check(not os.path.exists(m), "a metrics file was written by a refused run")

        # A robot the model accepts (a link without <inertial> is a massless frame) but the plant
        # cannot simulate (a moving body without mass): the plant's configure would throw, and
        # validate runs the plant's configure-time checks (issue 22 item 6), so deploy refuses it
        # before anything starts: exit 2, the deployment's file:line and the link named, no
        # metrics file.
        urdf = open(os.path.join(deploy_dir, "robots", "puma560.urdf")).read()
        inertial6 = re.search(r'(<link name="link6">\s*)<inertial>.*?</inertial>', urdf, flags=re.S)
        check(inertial6 is not None, "link 6 inertial not found")
        open(os.path.join(tmp, "massless6.urdf"), "w").write(urdf.replace(inertial6.group(0), inertial6.group(1)))
        sc = open(os.path.join(deploy_dir, "scenarios", "wrist-crossing.xml")).read()
        open(os.path.join(tmp, "massless6.xml"), "w").write(sc.replace("<plant ", '<robot urdf="massless6.urdf"/>\n  <plant ', 1))
        bad = os.path.join(tmp, "bad-configure.xml")
        t = text.replace('<param name="scenario" value="%s/scenarios/wrist-crossing.xml"/>' % deploy_dir,
                         '<param name="scenario" value="%s/massless6.xml"/>' % tmp, 1)
        open(bad, "w").write(t)
        r = run(bad, "--domain", str(domain), "--metrics", m)
        check(r.returncode == 2, "configure failure: exit %d %r" % (r.returncode, r.stderr[-800:]))
        check(r.stderr.startswith(bad + ":") and "link 'link6' (moved by joint 'joint6') has no <inertial>" in r.stderr,
              "configure failure not named: %r" % r.stderr)
        check("process 'main'" not in r.stderr, "a process was started: %r" % r.stderr)
        check(not os.path.exists(m), "a metrics file was written by a failed run")
        # The same over three processes: refused the same way, nothing started.
        bad_split = os.path.join(tmp, "bad-configure-split.xml")
        t = absolutise(open(os.path.join(deploy_dir, "wrist-crossing-split.xml")).read(), deploy_dir)
        t2 = t.replace('<param name="scenario" value="%s/scenarios/wrist-crossing.xml"/>' % deploy_dir,
                       '<param name="scenario" value="%s/massless6.xml"/>' % tmp, 1)
        check(t2 != t, "bad-configure split case does not apply")
        open(bad_split, "w").write(t2)
        r = run(bad_split, "--domain", str(domain))
        check(r.returncode == 2 and "signal" not in r.stderr and "link 'link6'" in r.stderr and
              "process 'plant'" not in r.stderr,
              "configure failure over three processes: exit %d, %r" % (r.returncode, r.stderr[-1500:]))

        # An output that is a directory, or in a directory that does not exist: refused before
        # anything starts (exit 2, the option and the path named), and the directory is left alone.
        adir = os.path.join(tmp, "a-directory")
        os.mkdir(adir)
        for option in ("--metrics", "--record"):
            r = run(good, "--domain", str(domain), option, adir)
            check(r.returncode == 2 and "%s '%s': is a directory (an output is written only to a regular file)" % (option, adir)
                  in r.stderr and "ended" not in r.stderr and os.path.isdir(adir),
                  "%s DIR: exit %d, %r" % (option, r.returncode, r.stderr[-800:]))
        r = run(good, "--domain", str(domain), "--metrics", "/no/such/dir/m.json")
        check(r.returncode == 2 and "--metrics '/no/such/dir/m.json': the directory /no/such/dir does not exist" in r.stderr
              and "ended" not in r.stderr, "--metrics in a missing directory: exit %d, %r" % (r.returncode, r.stderr[-800:]))

        # --duration: the lockstep run stops at 1 s of simulated time.
        m = os.path.join(tmp, "short.json")
        r = run(good, "--domain", str(domain), "--duration", "1", "--metrics", m)
        check(r.returncode == 0, "duration: exit %d %r" % (r.returncode, r.stderr))
        check("steps 1000," in r.stderr, "duration: the plant did not stop at 1000 steps: %r" % r.stderr)

        # A process killed with SIGKILL: the others stop cleanly, the exit status is 1 and says which.
        # Under the normal scheduler (copy_of: a fault at FIFO 80 starves the tests beside it) and,
        # for Ctrl-C, without the overload budget (a timing figure, not this test's subject).
        split = copy_of(rt_split_path, deploy_dir, tmp, scheduling=False, budgets=False)
        p = subprocess.Popen([exe, "deploy", split, "--domain", str(domain + 1)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        victim = None
        deadline = time.time() + 20
        while victim is None and time.time() < deadline:
            time.sleep(0.2)
            out = subprocess.run(["pgrep", "-f", "--", "--process estimation --domain %d" % (domain + 1)],
                                 capture_output=True, text=True).stdout.split()
            if out:
                victim = int(out[0])
        check(victim is not None, "the estimation process never appeared")
        if victim is not None:
            time.sleep(2.0)  # running by now
            os.kill(victim, signal.SIGKILL)
        t0 = time.time()
        try:
            out, err = p.communicate(timeout=40)
        except subprocess.TimeoutExpired:
            p.kill()
            out, err = p.communicate()
            check(False, "the deployment did not stop after a process was killed")
        check(p.returncode == 1, "killed process: exit %s" % p.returncode)
        check("process 'estimation' failed (killed by signal 9" in err, "killed process not named: %r" % err)
        check(time.time() - t0 < 15, "stopping took %.1f s" % (time.time() - t0))
        left = subprocess.run(["pgrep", "-f", "--", "--domain %d" % (domain + 1)], capture_output=True, text=True)
        check(left.stdout.strip() == "", "processes left running: %r" % left.stdout)

        # Ctrl-C (SIGINT to the supervisor): every process stops cleanly, exit status 0, report printed.
        p = subprocess.Popen([exe, "deploy", split, "--domain", str(domain + 2)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        time.sleep(4.0)
        p.send_signal(signal.SIGINT)
        try:
            out, err = p.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            out, err = p.communicate()
            check(False, "the deployment did not stop on SIGINT")
        check(p.returncode == 0, "SIGINT: exit %s %r" % (p.returncode, err))
        check(err.count("stopped by SIGTERM") + err.count("stopped by SIGINT") >= 1, "SIGINT: no reason: %r" % err)
        check(re.search(r"plant\s+plant\s+(active|finished)\s+[1-9]\d*", err) is not None,
              "SIGINT: no monitoring report: %r" % err)
        left = subprocess.run(["pgrep", "-f", "--", "--domain %d" % (domain + 2)], capture_output=True, text=True)
        check(left.stdout.strip() == "", "processes left running after SIGINT: %r" % left.stdout)

        # A failed deploy --record leaves no temporary folder (the supervisor's, under TMPDIR) and no
        # FILE.partial-*: a deployment that fails to start, and a recorder killed during the run.
        own_tmp = os.path.join(tmp, "own-tmpdir")
        os.mkdir(own_tmp)
        env = dict(os.environ, TMPDIR=own_tmp)
        rec_dir = os.path.join(tmp, "rec")
        os.mkdir(rec_dir)
        rec = os.path.join(rec_dir, "failed.mcap")
        r = subprocess.run([exe, "deploy", os.path.join(tmp, "bad-configure.xml"), "--domain", str(domain + 3),
                            "--record", rec, "--quiet"], capture_output=True, text=True, env=env)
        check(r.returncode == 2 and "link 'link6'" in r.stderr, "record, refused start: exit %d %r"
              % (r.returncode, r.stderr[-800:]))
        check(os.listdir(own_tmp) == [], "record, failed start: left in TMPDIR: %r" % os.listdir(own_tmp))
        check([f for f in os.listdir(rec_dir) if f != "failed.mcap"] == [],
              "record, failed start: left %r" % os.listdir(rec_dir))
        rec = os.path.join(rec_dir, "killed-recorder.mcap")
        rt_split = copy_of(rt_split_path, deploy_dir, tmp, scheduling=False)
        p = subprocess.Popen([exe, "deploy", rt_split, "--domain", str(domain + 3), "--record", rec, "--quiet",
                              "--duration", "6"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        recorder = None
        for _ in range(200):
            time.sleep(0.05)
            out = subprocess.run(["pgrep", "-f", "--", "record --output " + rec], capture_output=True,
                                 text=True).stdout.split()
            if out:
                recorder = int(out[0])
                break
        check(recorder is not None, "the recorder never appeared")
        if recorder is not None:
            time.sleep(4.0)  # realtime: running by now, and the run goes on without the recorder
            os.kill(recorder, signal.SIGKILL)
        try:
            out, err = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            out, err = p.communicate()
            check(False, "the deployment did not end after its recorder was killed")
        check(p.returncode == 1 and "the recorder failed (killed by signal 9 (Killed)) (run singularis record "
              "--recover %s)" % rec in err, "killed recorder: exit %d %r" % (p.returncode, err[-800:]))
        check(os.listdir(own_tmp) == [], "killed recorder: left in TMPDIR: %r" % os.listdir(own_tmp))
        check(sorted(os.listdir(rec_dir)) == ["killed-recorder.mcap"],
              "killed recorder: left %r" % os.listdir(rec_dir))
        r = subprocess.run([exe, "record", "--recover", os.path.join(tmp, "bad-configure.xml")], capture_output=True,
                           text=True)
        check(r.returncode == 2 and not [f for f in os.listdir(tmp) if ".partial-" in f],
              "record --recover of a file that is not MCAP: exit %d, %r, left %r"
              % (r.returncode, r.stderr, [f for f in os.listdir(tmp) if ".partial-" in f]))
    cli.finish()
else:
    sys.exit("unknown mode " + mode)
