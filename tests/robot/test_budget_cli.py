#!/usr/bin/env python3
"""Overload is never silent: the shipped realtime deployment's <budget>s against a run that breaks
them for real.

  test_budget_cli.py EXE DEPLOY_DIR DOMAIN

deploy/wrist-crossing-realtime.xml with its controller loaded inactive (a switch-group member
that never gets activated: no command ever reaches the plant, which holds the arm after its
command timeout, as it does when the controller starves; the metrics component, which runs on
the commands, left out): run under the supervisor and as one
process (--process), each exits with status 3 and a warning naming each budget, the measured
value and the limit (and a budget on kinematics' cycles, one of the runtime's figures of every
component, too); the plant's own counters in the report agree with the measured values.
"""
import os
import re
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import absolutise  # noqa: E402

exe, deploy_dir, domain = sys.argv[1], os.path.abspath(sys.argv[2]), int(sys.argv[3])
cli = CliCheck(exe, "deploy", "deploy.budget")
check = cli.check


with open(os.path.join(deploy_dir, "wrist-crossing-realtime.xml")) as f:
    text = f.read()
budgets = re.findall(r'<budget component="plant" counter="(\w+)"(?: per="(\w+)")? max="([^"]+)"/>', text)
check(len(budgets) >= 2, "the shipped realtime deployment states %d budgets, expected at least 2" % len(budgets))
starved = '<component type="osc_controller" name="controller" group="controllers" state="inactive">'
text = absolutise(text.replace('<component type="osc_controller" name="controller">', starved), deploy_dir)
check(starved in text, "the controller element was not found")
# The metrics component runs on the commands (it would never run, and its missing result would be
# a failure of its own): left out.
text, n = re.subn(r'\n\s*<component type="metrics".*?</component>', "", text, flags=re.S)
check(n == 1, "the metrics element was not found")
# A budget on one of the runtime's own figures (every component has them): kinematics runs.
text = text.replace('  <process name="main"', '  <budget component="kinematics" counter="cycles" max="0"/>\n  <process name="main"', 1)

with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "starved.xml")
    with open(path, "w") as f:
        f.write(text)
    for how, extra in (("supervised", []), ("one process", ["--process", "main"])):
        r = cli.run(path, "--domain", str(domain), "--duration", "1", *extra)
        domain += 1
        check(r.returncode == 3, "%s: exit %d, expected 3 (over budget): %s" % (how, r.returncode, r.stderr))
        for counter, per, limit in budgets:
            what = counter + (" / " + per if per else "")
            m = re.search(r"warning: over budget: .*starved\.xml:\d+:\d+: budget of component 'plant': %s = "
                          r"([0-9.e+-]+), exceeds max ([0-9.e+-]+)" % re.escape(what), r.stderr)
            check(m is not None, "%s: no over-budget warning for %s: %s" % (how, what, r.stderr))
            if m:
                check(float(m.group(2)) == float(limit), "%s: %s: limit %s, expected %s" % (how, what, m.group(2), limit))
                check(float(m.group(1)) > float(limit), "%s: %s: %s is not over %s" % (how, what, m.group(1), limit))
        m = re.search(r"warning: over budget: .*budget of component 'kinematics': cycles = (\d+), exceeds max 0\n", r.stderr)
        check(m is not None and int(m.group(1)) > 500, "%s: no over-budget warning for kinematics' cycles: %s" % (how, r.stderr))
        # The plant really held: its counters in the report (a row per component, counters after it).
        m = re.search(r"\bcommands_missing (\d+)", r.stderr)
        s = re.search(r"\bsteps (\d+)", r.stderr)
        check(m is not None and s is not None and int(m.group(1)) == int(s.group(1)) and int(s.group(1)) > 500,
              "%s: the plant's report does not show every step without a command: %s" % (how, r.stderr[-3000:]))
cli.finish()
