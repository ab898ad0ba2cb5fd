#!/usr/bin/env python3
"""`singularis validate` on the shipped deployment and on broken copies of it."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
import tempfile

exe, deploy_dir = sys.argv[1], sys.argv[2]
cli = CliCheck(exe, "validate", "cli.validate")
check, run = cli.check, cli.run


good = os.path.join(deploy_dir, "wrist-crossing.xml")
r = run(good)
check(r.returncode == 0 and "ok (1 process, 6 components)" in r.stdout, "shipped deployment: %r %r" % (r.stdout, r.stderr))

text = open(good).read()
# The copies live in a temporary directory: make the file's relative paths absolute.
for attr in ('file="', 'value="'):
    for sub in ("profiles/", "scenarios/", "robots/"):
        text = text.replace(attr + sub, attr + os.path.join(deploy_dir, sub))
cases = [
    # (replace, by, expected fragment of the one error)
    ('<param name="law" value="paper"/>\n      <input port="model"', '<param name="law" value="pepper"/>\n      <input port="model"',
     "component 'controller'"),
    ('<trigger inputs="cmd"/>', '<trigger inputs="cmd"/>\n      <param name="dtt" value="0.001"/>',
     "component 'plant'"),
    # The scenario is named once: a component that names another one is refused, naming both places.
    ('<trigger inputs="model regions"/>',
     '<trigger inputs="model regions"/>\n      <param name="scenario" value="%s/scenarios/wrist-hold.xml"/>' % deploy_dir,
     "component 'trajectory' parameter 'scenario': '%s/scenarios/wrist-hold.xml' disagrees with" % deploy_dir),
    # A deployment parameter that no component takes.
    ('<param name="scenario"', '<param name="robot" value="x.urdf"/>\n  <param name="scenario"',
     "deployment parameter 'robot': no component of the deployment declares"),
    # The trajectory follows the active controller's law through its command input.
    ('      <input port="command" topic="torque" qos="lockstep_command"/>\n', '',
     "component 'trajectory' port 'command'"),
    ('<input port="cmd" topic="torque" qos="lockstep_command"/>', '<input port="cmd" topic="torque" qos="no_such_profile"/>',
     "no_such_profile"),
    ('<component type="kinematics"', '<component type="kinematic"', "unknown component type 'kinematic'"),
]
with tempfile.TemporaryDirectory() as tmp:
    for old, new, needle in cases:
        check(old in text, "test case does not apply: %r" % old)
        bad = os.path.join(tmp, "bad.xml")
        with open(bad, "w") as f:
            f.write(text.replace(old, new, 1))
        r = run(bad)
        check(r.returncode == 2, "%s: exit %d" % (needle, r.returncode))
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        check(any(needle in l and l.startswith(bad + ":") for l in lines), "%s: stderr %r" % (needle, r.stderr))
        check(r.stdout == "", "%s: printed %r" % (needle, r.stdout))

cli.finish()
