#!/usr/bin/env python3
"""`singularis validate` on the shipped deployment and on broken copies of it."""
import os
import subprocess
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
# What configure would refuse is refused by validate too (Component::checkParameters): each case
# also names the one place the error is reported at.
cases += [
    # A URDF that is not the scenario's robot (here no file at all).
    ('<param name="law" value="paper"/>', '<param name="law" value="paper"/>\n      <param name="urdf" value="1,2"/>',
     "component 'controller' parameter 'urdf': '"),
    # An offset that is not three numbers.
    ('<trigger inputs="state"/>', '<trigger inputs="state"/>\n      <param name="offset" value="0 0"/>',
     "component 'kinematics' parameter 'offset': expected three numbers \"x y z\", got '0 0'"),
    # A scenario that is a device: reported once, at the deployment's <param>.
    ('value="%s/scenarios/wrist-crossing.xml"' % deploy_dir, 'value="/dev/null"',
     "deployment parameter 'scenario': /dev/null: not a regular file (a scenario file was expected)"),
]
with tempfile.TemporaryDirectory() as tmp:
    # A scenario whose robot is physically impossible (a link of negative mass).
    urdf = open(os.path.join(deploy_dir, "robots", "puma560.urdf")).read()
    check('<mass value="17.4"/>' in urdf, "the PUMA's link 2 mass")
    with open(os.path.join(tmp, "heavy.urdf"), "w") as f:
        f.write(urdf.replace('<mass value="17.4"/>', '<mass value="-17.4"/>'))
    scenario = open(os.path.join(deploy_dir, "scenarios", "wrist-crossing.xml")).read()
    with open(os.path.join(tmp, "heavy.xml"), "w") as f:
        f.write(scenario.replace('<plant ', '<robot urdf="heavy.urdf"/>\n  <plant ', 1))
    cases.append(('value="%s/scenarios/wrist-crossing.xml"' % deploy_dir, 'value="%s/heavy.xml"' % tmp,
                  "deployment parameter 'scenario': %s/heavy.xml: robot: %s/heavy.urdf:41: link 'link2': <mass> value "
                  "-17.4: expected a finite number > 0 kg" % (tmp, tmp)))
    # What the plant or a component refuses at configure, validate refuses too: a start angle
    # beside the scenario's, a budget on a counter the plant does not have.
    cases.append(('<trigger inputs="cmd"/>', '<trigger inputs="cmd"/>\n      <param name="q0" value="1 2"/>',
                  "component 'plant' parameter 'q0': given by the scenario"))
    cases.append(('  <process name="main"', '  <budget component="plant" counter="bogus" max="1"/>\n  <process name="main"',
                  "budget counter 'bogus': component 'plant' (ode_plant) has no such counter; its counters: "))
    # Physically absurd robots (tests/model/bad_urdf; a link of 1e30 kg aborted every process inside
    # ODE), and a moving link without <inertial> (the URDF loader takes it for a frame; the plant
    # cannot simulate it), each named with its file and line by validate; plant, sim and deploy of
    # the same refuse it the same way, exit 2, no signal.
    corpus = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "model", "bad_urdf")
    massless = urdf
    start = massless.find('<link name="link2">')
    end = massless.find('</link>', start)
    massless = massless[:start] + '<link name="link2">\n  ' + massless[end:]
    with open(os.path.join(tmp, "massless.urdf"), "w") as f:
        f.write(massless)
    absurd = []
    for name, fragment in [("mass_too_large.urdf", "mass_too_large.urdf:9: link 'upper': <mass> value 1e30"),
                           ("com_at_infinity.urdf", "com_at_infinity.urdf:"),
                           ("self_parented_joint.urdf", "self_parented_joint.urdf:14: joint 'shoulder'"),
                           ("massless.urdf", "link 'link2' (moved by joint 'joint2') has no <inertial>")]:
        path = os.path.join(tmp, name) if name == "massless.urdf" else os.path.abspath(os.path.join(corpus, name))
        sc = os.path.join(tmp, "sc_" + name + ".xml")
        with open(sc, "w") as f:
            f.write(scenario.replace('<plant ', '<robot urdf="%s"/>\n  <plant ' % path, 1))
        absurd.append((sc, path, fragment))
        cases.append(('value="%s/scenarios/wrist-crossing.xml"' % deploy_dir, 'value="%s"' % sc,
                      fragment if name == "massless.urdf" else
                      "deployment parameter 'scenario': %s: robot: %s/%s" % (sc, os.path.dirname(path), fragment)))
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
    for sc, path, fragment in absurd:
        for args in (["plant", "--urdf", path, "--q0", "0,0,0,0,0,0", "--duration", "0.01",
                      "--csv", os.path.join(tmp, "p.csv")],
                     ["sim", "--scenario", sc, "--controller", "paper", "--csv", os.path.join(tmp, "s.csv")]):
            r = subprocess.run([exe] + args, capture_output=True, text=True, timeout=120)
            lines = [l for l in r.stderr.splitlines() if l.strip()]
            check(r.returncode == 2 and len(lines) == 1 and fragment in lines[0],
                  "%s: exit %d (a signal is negative), stderr %r" % (" ".join(args[:3]), r.returncode, r.stderr))
            check(not os.path.exists(os.path.join(tmp, "p.csv")) and not os.path.exists(os.path.join(tmp, "s.csv")),
                  "%s left its CSV" % args[0])
    bad = os.path.join(tmp, "bad.xml")
    with open(bad, "w") as f:
        f.write(text.replace('value="%s/scenarios/wrist-crossing.xml"' % deploy_dir, 'value="%s"' % absurd[0][0], 1))
    r = subprocess.run([exe, "deploy", bad, "--domain", "168"], capture_output=True, text=True, timeout=120)
    check(r.returncode == 2 and absurd[0][2] in r.stderr, "deploy of a 1e30 kg link: exit %d, stderr %r" %
          (r.returncode, r.stderr))

# A trigger period shorter than a thread can keep (the realtime deployment's plant).
rt = open(os.path.join(deploy_dir, "wrist-crossing-realtime.xml")).read()
for attr in ('file="', 'value="'):
    for sub in ("profiles/", "scenarios/", "robots/"):
        rt = rt.replace(attr + sub, attr + os.path.join(deploy_dir, sub))
check('<trigger period="0.001"/>' in rt, "the realtime plant's trigger")
with tempfile.TemporaryDirectory() as tmp:
    bad = os.path.join(tmp, "bad.xml")
    with open(bad, "w") as f:
        f.write(rt.replace('<trigger period="0.001"/>', '<trigger period="1e-9"/>', 1))
    r = run(bad)
    lines = [l for l in r.stderr.splitlines() if l.strip()]
    check(r.returncode == 2 and len(lines) == 1 and lines[0].startswith(bad + ":") and
          "component 'plant': period 1e-09 s is shorter than the 1e-05 s a thread woken by the system clock can keep"
          in lines[0], "period 1e-9: exit %d, stderr %r" % (r.returncode, r.stderr))

cli.finish()
