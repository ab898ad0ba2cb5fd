#!/usr/bin/env python3
"""Bad command lines, for every verb and every option, each refused with exit 2 and one line:

  test_cli_fuzz.py EXE SOURCE_DIR DOMAIN

Every verb's options are read from its --help (so a new option is fuzzed without a change here);
each verb has a valid base command line (below) that the case breaks in one place:

  * numbers: hexadecimal (0x50), a fraction for an integer (1.5), 1e3 for an integer, negative,
    nan, inf, -inf, overflow (1e400, 99999999999999999999), empty, blanks, trailing garbage;
  * words: an empty value, a choice that is not one (ON, bogus);
  * an option given twice, an option without its value, an unknown option (--bogus, -z), a stray
    argument;
  * input files: missing, a directory, a scratch device node that reads as empty (c 1 3), one that
    never ends (c 1 5, what /dev/zero is), a FIFO nobody writes;
  * conflicting options (record --recover F -o X must not rewrite F, --topics with --all, ...).

A refusal must be exit status 2, exactly one line on stderr naming the option (or the file, or
the conflicting options), no signal, within the timeout, and nothing created or changed in the
case's directory (each case runs in a directory of its own, holding a recording and a CSV that
must stay as they were). A program that serves until stopped (record, bridge) and is still running
after a few seconds has accepted its command line. DDS traffic, if any, stays on DOMAIN.
"""
import os
import re
import shutil
import stat
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fuzz_support import Surface, refused_naming  # noqa: E402

exe, src, domain = sys.argv[1], sys.argv[2], sys.argv[3]
deploy = os.path.join(src, "deploy")
hold = os.path.join(deploy, "wrist-hold.xml")
swap = os.path.join(deploy, "controller-swap.xml")
secure = os.path.join(deploy, "controller-swap-secure.xml")
Q = "0,0,0,0,0,0"


def help_options(words):
    """(name, metavar or None) of every option in `singularis WORDS --help`."""
    r = subprocess.run([exe, *words, "--help"], capture_output=True, text=True)
    opts = []
    for line in r.stdout.splitlines():
        m = re.match(r"^  (?:-\w,)?--([a-z0-9-]+)(?: ([^ ].*?))?(?:  |$)", line)
        if m and m.group(1) != "help":
            opts.append((m.group(1), m.group(2)))
    return opts


# The recording the cases read (made once); everything else a case names is made in its own
# directory: a copy of the recording, a CSV that must not change, a scratch device node that reads
# as empty (c 1 3, what /dev/null is), one that never ends (c 1 5, /dev/zero), a FIFO nobody
# writes, an empty directory, a directory that holds a file, a valid fragment for switch --load.
fixtures = tempfile.mkdtemp(prefix="singularis-cli-fuzz-fixtures-")
rec = os.path.join(fixtures, "rec.mcap")
r = subprocess.run([exe, "deploy", hold, "--record", rec, "--duration", "0.2", "--domain", domain, "--quiet"],
                   capture_output=True, text=True, timeout=300)
if r.returncode != 0 or not os.path.isfile(rec):
    print("FAIL: the fixture recording could not be made: exit %d, %s" % (r.returncode, r.stderr[-2000:]))
    sys.exit(1)
FRAGMENT = """<component type="osc_controller" name="extra" group="controllers" state="inactive">
  <trigger inputs="model regions ref"/>
  <param name="law" value="dls"/>
  <input port="model" topic="model_state" qos="lockstep"/>
  <input port="regions" topic="region_state" qos="lockstep"/>
  <input port="ref" topic="task_reference" qos="lockstep"/>
  <output port="cmd" topic="torque" qos="lockstep_command"/>
</component>
"""


def prepare(scratch):
    shutil.copy(rec, os.path.join(scratch, "rec.mcap"))
    with open(os.path.join(scratch, "old.csv"), "w") as f:
        f.write("t,q1\n0,0\n")
    with open(os.path.join(scratch, "frag.xml"), "w") as f:
        f.write(FRAGMENT)
    os.mknod(os.path.join(scratch, "null"), 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    os.mknod(os.path.join(scratch, "zero"), 0o666 | stat.S_IFCHR, os.makedev(1, 5))
    os.mkfifo(os.path.join(scratch, "fifo"))
    os.mkdir(os.path.join(scratch, "dir"))
    os.mkdir(os.path.join(scratch, "full"))
    with open(os.path.join(scratch, "full", "mine.txt"), "w") as f:
        f.write("mine\n")
    return {}


try:
    os.mknod(os.path.join(fixtures, "probe"), 0o666 | stat.S_IFCHR, os.makedev(1, 3))
except PermissionError:
    print("FAIL: mknod needs root (CAP_MKNOD): this test makes scratch device nodes")
    sys.exit(1)
null, zero, fifo, a_dir, full = "{tmp}/null", "{tmp}/zero", "{tmp}/fifo", "{tmp}/dir", "{tmp}/full"
missing = "{tmp}/no-such-file"


D = ["--domain", domain]
# A valid command line per verb: what the case breaks. {tmp} is the case's directory.
BASES = {
    "model": ["model", "--q", Q],
    "plant": ["plant", "--q0", Q, "--duration", "0.001", "--csv", "{tmp}/out.csv"],
    "sim": ["sim", "--scenario", "wrist-hold", "--controller", "osc"],
    "validate": ["validate", hold],
    "security": ["security", "init", secure, "--keystore", "{tmp}/ks"],
    "deploy": ["deploy", hold, "--duration", "0.01", "--quiet", *D],
    "switch": ["switch", "--activate", "dls", "--timeout", "0.3", *D],
    "record": ["record", "-o", "{tmp}/out.mcap", "--quiet", *D],
    "replay": ["replay", "{tmp}/rec.mcap", "--fast", "--quiet", *D],
    "analyze": ["analyze", "{tmp}/rec.mcap"],
    "topic list": ["topic", "list", "--wait", "0", *D],
    "topic echo": ["topic", "echo", "joint_state", "--wait", "0", *D],
    "topic hz": ["topic", "hz", "joint_state", "--wait", "0", *D],
    "topic info": ["topic", "info", "joint_state", "--wait", "0", *D],
    "param get": ["param", "get", "plant", "--deployment", hold, "--wait", "0", *D],
    "describe": ["describe", "--plugin", "singularis_components"],
    "list-controllers": ["list-controllers", "--deployment", swap, "--wait", "0", *D],
    "bridge": ["bridge", "--port", "0", "--quiet", *D],
    "info": ["info", "{tmp}/rec.mcap"],
    "completion": ["completion", "bash"],
}
SERVES = {"record", "bridge"}  # run until stopped
INTEGER = {"N", "K", "KiB"}
REAL = {"S", "KG", "F", "R", "COUNTS"}
OUTPUTS = {"csv", "json", "markdown", "output", "metrics", "record", "times", "ready-file", "report-out", "write-scenario"}
# Options whose value is a list or a vector: not fuzzed with scalar numbers.
VECTORS = {"q", "qd", "qdd", "q0", "qd0"}
# The base of an option that belongs to another mode of its verb.
MODE_BASES = {
    ("switch", "load"): ["switch", "--load", "{tmp}/frag.xml", "--process", "control", "--timeout", "0.3", *D],
    ("switch", "library"): ["switch", "--load", "{tmp}/frag.xml", "--process", "control", "--timeout", "0.3", *D],
    ("switch", "process"): ["switch", "--load", "{tmp}/frag.xml", "--process", "control", "--timeout", "0.3", *D],
    ("record", "recover"): ["record", "--recover", "{tmp}/rec.mcap"],
    ("record", "log-time"): ["record", "-o", "{tmp}/out.mcap", "--deployment", hold, "--quiet", *D],
    ("deploy", "log-time"): ["deploy", hold, "--duration", "0.01", "--quiet", "--record", "{tmp}/o.mcap", *D],
    ("sim", "scenarios"): ["sim", "--compare", "--scenarios", "wrist-hold", "--controllers", "osc"],
    ("sim", "controllers"): ["sim", "--compare", "--scenarios", "wrist-hold", "--controllers", "osc"],
    ("sim", "markdown"): ["sim", "--compare", "--scenarios", "wrist-hold", "--controllers", "osc"],
}


def is_file(meta):
    return any(k in meta for k in ("FILE", "DIR", "LIB"))


def with_option(base, name, value):
    """base with --name set to value (replacing its own --name, if any)."""
    out, skip = [], False
    for i, a in enumerate(base):
        if skip:
            skip = False
            continue
        if a in ("--" + name, "-o" if name == "output" else None):
            skip = True
            continue
        out.append(a)
    return out + ["--" + name, value]


surface = Surface("cli")


def add(name, argv, *needles, stop_after=None, timeout=40):
    surface.add(name, [exe, *argv], refused_naming(*needles), prepare=prepare, timeout=timeout,
                stop_after=stop_after)


verbs = [v for v in BASES]
listed = subprocess.run([exe, "--help"], capture_output=True, text=True).stdout
for word in re.findall(r"^  ([a-z][a-z-]+) ", listed, re.M):
    if word not in BASES and word not in ("topic", "param"):
        print("FAIL: verb '%s' has no base command line in test_cli_fuzz.py" % word)
        sys.exit(1)

for verb in verbs:
    words = verb.split()
    serve = 5.0 if verb in SERVES else None
    for name, meta in help_options(words):
        base = MODE_BASES.get((verb, name), BASES[verb])
        if meta is None:  # a flag
            add("%s --%s twice" % (verb, name), base + ["--" + name, "--" + name], "--" + name, stop_after=serve)
            add("%s --%s=value" % (verb, name), base + ["--%s=yes" % name], "--" + name, stop_after=serve)
            continue
        option = "--" + name
        add("%s %s without a value" % (verb, option), base + [option], option, stop_after=serve)
        add("%s %s ''" % (verb, option), with_option(base, name, ""), option, stop_after=serve)
        if name not in ("plugin", "set"):
            add("%s %s twice" % (verb, option), base + [option, "a", option, "b"], option, stop_after=serve)
        if name in VECTORS:
            for bad in ["0x1,0,0,0,0,0", "nan,0,0,0,0,0", "0,0,0", "1e400,0,0,0,0,0", "0,,0,0,0,0", " 1,0,0,0,0,0"]:
                add("%s %s %r" % (verb, option, bad), with_option(base, name, bad), option)
            continue
        kind = meta.split()[0]
        if kind in INTEGER or kind in REAL:
            bad_numbers = ["0x50", "-1", "nan", "inf", "-inf", "1e400", " 5", "5x", "99999999999999999999"]
            if kind in INTEGER:
                bad_numbers += ["1.5", "1e3", "+"]
            for bad in bad_numbers:
                add("%s %s %r" % (verb, option, bad), with_option(base, name, bad), option, stop_after=serve)
        elif "|" in kind and not is_file(kind) and "NAME" not in kind:
            for bad in ["ON", "bogus"]:
                add("%s %s %r" % (verb, option, bad), with_option(base, name, bad), option, stop_after=serve)
        elif name in OUTPUTS:
            for bad in [a_dir, null, fifo, missing + "/x"]:
                needle = missing if bad.startswith(missing) else bad
                add("%s %s %s" % (verb, option, bad), with_option(base, name, bad), needle, stop_after=serve)
        elif (verb, name) == ("switch", "library"):
            pass  # a path on the deployment's host, checked there (plugin_guard.cli)
        elif is_file(meta):
            # security init makes a keystore that does not exist yet, and fills an empty directory.
            bads = [null, zero, fifo, full] if verb == "security" else [missing, a_dir, null, zero, fifo]
            for bad in bads:
                add("%s %s %s" % (verb, option, bad), with_option(base, name, bad), bad, stop_after=serve)
    add("%s --bogus" % verb, BASES[verb] + ["--bogus"], "--bogus", stop_after=serve)
    add("%s -z" % verb, BASES[verb] + ["-z"], "-z", stop_after=serve)
    if verb not in ("validate", "analyze", "info", "replay", "deploy", "security", "topic echo", "topic hz",
                    "describe", "completion"):
        add("%s stray" % verb, BASES[verb] + ["stray"], "stray", stop_after=serve)

# Positional input files of the verbs that take one.
for verb, make in [("validate", lambda f: ["validate", f]), ("deploy", lambda f: ["deploy", f, "--quiet", *D]),
                   ("analyze", lambda f: ["analyze", f]), ("info", lambda f: ["info", f]),
                   ("replay", lambda f: ["replay", f, "--fast", *D]),
                   ("security check", lambda f: ["security", "check", f, "--keystore", "{tmp}/ks"])]:
    for bad in [missing, a_dir, null, zero, fifo]:
        add("%s %s" % (verb, bad), make(bad), bad)

# Conflicting options.
CONFLICTS = [
    (["record", "--recover", "{tmp}/rec.mcap", "-o", "{tmp}/x.mcap"], ["--recover", "--output"]),
    (["record", "--recover", "{tmp}/rec.mcap", "--topics", "a"], ["--recover", "--topics"]),
    (["record", "-o", "{tmp}/x.mcap", "--topics", "a", "--all", *D], ["--topics", "--all"]),
    (["record", "-o", "{tmp}/x.mcap", "--log-time", "sim", *D], ["--log-time"]),
    (["bridge", "--topics", "a", "--all", *D], ["--topics", "--all"]),
    (["replay", "{tmp}/rec.mcap", "--rate", "2", "--fast", *D], ["--rate", "--fast"]),
    (["describe", "--json", "--markdown"], ["--json", "--markdown"]),
    (["sim", "--compare", "--scenario", "wrist-hold"], ["--scenario", "--compare"]),
    (["sim", "--compare", "--csv", "{tmp}/x.csv"], ["--csv", "--compare"]),
    (["sim", "--scenario", "wrist-hold", "--controller", "osc", "--markdown", "{tmp}/x.md"], ["--markdown", "--compare"]),
    (["sim", "--scenario", "wrist-hold", "--controller", "osc", "--json", "{tmp}/x", "--csv", "{tmp}/x"],
     ["--csv", "--json"]),
    (["deploy", hold, "--process", "main", "--record", "{tmp}/x.mcap", *D], ["--record", "--process"]),
    (["deploy", hold, "--log-time", "sim", *D], ["--log-time", "--record"]),
    (["deploy", hold, "--metrics", "{tmp}/x", "--record", "{tmp}/x", *D], ["--metrics", "--record"]),
    (["switch", "--activate", "dls", "--load", "{tmp}/x.xml", "--process", "p", *D], ["--activate", "--load"]),
    (["switch", "--strict", "--best-effort", "--activate", "dls", *D], ["--strict", "--best-effort"]),
    (["analyze", "{tmp}/rec.mcap", "--csv", "{tmp}/rec.mcap"], ["--csv"]),
    (["plant", "--q0", Q, "--duration", "1e9", "--dt", "1e-5", "--csv", "{tmp}/x.csv"], ["--duration"]),
]
for argv, needles in CONFLICTS:
    serve = 5.0 if argv[0] in SERVES else None
    add("conflict: " + " ".join(argv[:6]), argv, *needles, stop_after=serve)

surface.run()
shutil.rmtree(fixtures, ignore_errors=True)
sys.exit(surface.report())
