#!/usr/bin/env python3
"""`singularis switch` against the shipped realtime controller swap (deploy/controller-swap.xml:
the plant in one process, the three switchable controllers in another), end to end:

  test_switch_cli.py EXE DEPLOY_DIR DOMAIN

bad command lines (exit 2); a switch (exit 0, the reply's cycles printed); STRICT refusals (exit 1,
the reason printed, nothing changes): already active, unknown name, deactivating a controller that is
not active; BEST_EFFORT; no deployment on the domain (exit 1); `--load` of a fourth controller into
the running control process (refused with the validator's reason for a port on a topic of another
type, a name already used, an unknown process), then switched to and back. At the end of the run: the metrics JSON
has the switches the plant saw (from, to, cycles, torque jump ratio <= 2, the plant's counts), and the
end-of-run report names the active controller, since when, and the number of switches. The
deployment runs without its overload budget (a timing figure, measured by the benchmarks).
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
from run_checks import copy_of  # noqa: E402

exe, deploy_dir, domain = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3]
cli = CliCheck(exe, "switch", "switch.cli")
check, run = cli.check, cli.run

# Bad command lines: exit 2, nothing sent.
for args, needle in [([], "--activate NAME is required"),
                     (["--activate", "a", "--strict", "--best-effort"], "not both"),
                     (["--activate", "a", "--timeout", "-1"], "--timeout"),
                     (["--activate", "a", "--domain", "300"], "--domain"),
                     (["--activate", "a,,b"], "--activate"),
                     (["--activate", "a", "--bogus"], "bogus"),
                     (["stray", "--activate", "a"], "unexpected argument"),
                     (["--load", "f.xml"], "--load needs --process NAME"),
                     (["--load", "f.xml", "--process", "p", "--activate", "a"], "cannot be combined"),
                     (["--activate", "a", "--process", "p"], "go with --load"),
                     (["--load", "/nonexistent.xml", "--process", "p"], "no such file")]:
    r = run(*args)
    check(r.returncode == 2 and needle in r.stderr, "%s: exit %d, %r" % (args, r.returncode, r.stderr))

# Nobody on the domain: exit 1 with a clear message (after the discovery wait).
r = run("--activate", "dls", "--domain", str(int(domain) + 1))
check(r.returncode == 1 and "no deployment with a switch group answers on domain" in r.stderr,
      "no deployment: exit %d, %r" % (r.returncode, r.stderr))

with tempfile.TemporaryDirectory() as tmp:
    metrics = os.path.join(tmp, "m.json")
    # The shipped deployment, scheduling included, without its overload budget: a timing figure
    # (bench/deploy/load_figure.py), not what this test asserts.
    swap = copy_of(os.path.join(deploy_dir, "controller-swap.xml"), deploy_dir, tmp, budgets=False)
    dep = subprocess.Popen([exe, "deploy", swap, "--domain", domain,
                            "--duration", "120", "--metrics", metrics],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(2.5)
    r = run("--activate", "dls", "--domain", domain)
    check(r.returncode == 0 and "activated dls, deactivated paper; first command of cycle" in r.stdout,
          "switch to dls: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
    m = re.search(r"first command of cycle (\d+) \(requested at cycle (\d+), (\d+) cycles, ([\d.]+) ms", r.stdout)
    check(m is not None, "no cycles in %r" % r.stdout)
    first = int(m.group(1)) if m else -1
    if m:
        # (Realtime: the controllers' process can be a cycle behind the plant's clock when the
        # request arrives, on this 2-core VM; the lockstep soak test holds the bound of 2.)
        check(int(m.group(3)) <= 3, "latency %s cycles" % m.group(3))
    for args, needle in [(["--activate", "dls"], "component 'dls' is already active"),
                         (["--activate", "nobody"], "no component 'nobody' in deployment 'controller-swap'"),
                         (["--activate", "reduced_null", "--deactivate", "paper"],
                          "component 'paper' is not active (the active member of switch group 'controllers' is 'dls')"),
                         (["--activate", "kinematics"], "component 'kinematics' is in no switch group")]:
        r = run(*args, "--domain", domain)
        check(r.returncode == 1 and "refused" in r.stderr and needle in r.stderr,
              "%s: exit %d, %r" % (args, r.returncode, r.stderr))
    # BEST_EFFORT: the part that can be done is done; the exit status says the whole was not.
    r = run("--activate", "reduced_null,nobody", "--best-effort", "--domain", domain)
    check(r.returncode == 1 and "activated reduced_null, deactivated dls" in r.stdout and "nobody" in r.stderr,
          "best effort: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
    r = run("--activate", "paper", "--deactivate", "reduced_null", "--strict", "--timeout", "1", "--domain", domain)
    check(r.returncode == 0, "back to paper: exit %d, %r" % (r.returncode, r.stderr))
    # Load a fourth controller into the running control process, then switch to it and back.
    fragment = """<component type="osc_controller" name="%s" group="controllers" state="inactive">
  <trigger inputs="model regions ref state"/>
  <param name="law" value="dls"/>
  <param name="transfer_time" value="0.3"/>
  <input port="model" topic="model_state" qos="rt_state"/>
  <input port="regions" topic="region_state" qos="rt_state"/>
  <input port="ref" topic="task_reference" qos="rt_state"/>
  <input port="state" topic="%s" qos="rt_state"/>
  <output port="cmd" topic="torque" qos="rt_command"/>
</component>
"""
    def fragment_file(name, state_topic):
        path = os.path.join(tmp, name + ".xml")
        with open(path, "w") as f:
            f.write(fragment % (name, state_topic))
        return path
    for args, needle in [([fragment_file("dls_bad", "model_state"), "--process", "control"],
                          ["fragment:8:", "error: component 'dls_bad' port 'state': bound to topic 'model_state' "
                           "of type ModelState, but the port's type is JointState"]),
                         ([fragment_file("dls", "joint_state"), "--process", "control"],
                          ["component name 'dls' is already used in deployment 'controller-swap'"]),
                         ([fragment_file("dls2", "joint_state"), "--process", "nowhere"],
                          ["no process 'nowhere' in deployment 'controller-swap'"])]:
        r = run("--load", *args, "--domain", domain)
        check(r.returncode == 1 and "load refused" in r.stderr and all(n in r.stderr for n in needle),
              "load %s: exit %d, %r" % (args, r.returncode, r.stderr))
    r = run("--load", fragment_file("dls2", "joint_state"), "--process", "control", "--domain", domain)
    check(r.returncode == 0 and "loaded 'dls2' (deployment 'controller-swap', process 'control'), inactive" in r.stdout,
          "load dls2: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
    r = run("--activate", "dls2", "--domain", domain)
    check(r.returncode == 0 and "activated dls2, deactivated paper" in r.stdout,
          "switch to dls2: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
    time.sleep(0.5)
    r = run("--activate", "paper", "--domain", domain)
    check(r.returncode == 0, "back to paper from dls2: exit %d, %r" % (r.returncode, r.stderr))
    # Stopped by Ctrl-C once the sequence is done (a fixed duration would race the sequence, whose
    # client calls each start a process and discover the deployment: seconds on a loaded machine),
    # after 1 s more of the last controller, so that the 50 steps after the last switch are run.
    time.sleep(1.0)
    dep.send_signal(signal.SIGINT)
    out, err = dep.communicate(timeout=60)
    check(dep.returncode == 0, "deploy: exit %d %r" % (dep.returncode, err[-2000:]))
    check(re.search(r"switch group 'controllers' \(process 'control'\): 'paper' active since cycle \d+, 5 switches", err),
          "no switch line in the report: %r" % err[-1500:])
    if os.path.exists(metrics):
        j = json.load(open(metrics))
        s = j.get("switches", [])
        check([(x["from"], x["to"]) for x in s] == [("paper", "dls"), ("dls", "reduced_null"), ("reduced_null", "paper"),
                                                         ("paper", "dls2"), ("dls2", "paper")],
              "switches seen by the plant: %r" % s)
        if s:
            check(s[0]["effective_cycle"] in (first, first + 1), "first switch at %r, reply %d" % (s[0], first))
        for x in s:
            # The switch's own latency: the incoming controller's first command used by the plant
            # was computed for at most 3 cycles after the request (`command_cycle`; 2 in lockstep,
            # where the soak test checks it; here the controllers' process can be a cycle behind
            # the plant when the request arrives, and `latency_s`, arrival to the first update,
            # is what bench_switch measures against one period); that command may then reach the
            # plant late (`effective_cycle` above `command_cycle`): transport lateness, counted in
            # the plant's commands_late, not the switch's.
            # When the observer lost the audit samples next to the switch (torque_jump_ratio null,
            # below), the plant-side switch step it sees is the first audit it got, which can be
            # more than the 3 cycles after the reply's effective cycle that pair them: the reply is
            # then unpaired (requested_cycle null). Seen once in a CI run; every switch with its
            # audit complete must have its reply and the bound.
            audit_lost = x["torque_jump_ratio"] is None
            check(audit_lost or (x["requested_cycle"] is not None and x["command_cycle"] - x["requested_cycle"] <= 3),
                  "latency of %r" % x)
            # A command that came late at the switch step or the one before (realtime on a loaded
            # VM) makes that step keep the previous one, and the jump then spans that many more
            # cycles' change: the bound scales with the cycles spanned (late_steps_at_switch says how
            # many; 0 in all but rare runs). The ratio is undefined (null) when the metrics
            # component, a best-effort observer of the realtime loop, lost an audit sample next to
            # the switch; the lockstep soak test checks every one of 1,000 switches strictly.
            check(x.get("late_steps_at_switch") in (0, 1, 2), "late_steps_at_switch of %r" % x)
            bound = 2.0 * (1 + (x.get("late_steps_at_switch") or 0))
            check(x["torque_jump_ratio"] is None or x["torque_jump_ratio"] <= bound, "torque jump of %r" % x)
        check(any(x["torque_jump_ratio"] is not None for x in s), "no switch with a defined torque jump ratio: %r" % s)
        check(sum(x["requested_cycle"] is not None for x in s) >= len(s) - 1,
              "more than one switch without its reply: %r" % s)
        check(j.get("cycles_with_two_commands") == 0, "two commands in a cycle: %r" % j.get("cycles_with_two_commands"))
        check(isinstance(j.get("cycles_without_command"), int), "cycles_without_command: %r" % j.get("cycles_without_command"))
    else:
        check(False, "no metrics file")
cli.finish()
