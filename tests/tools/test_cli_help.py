#!/usr/bin/env python3
"""The command line as a user meets it: --help on every verb, --version, exit statuses, bash completion.

Checked against sources independent of the verb table: the options each verb's source file reads
(args.has/get/getOr/getAll("NAME") in tools/singularis/VERB_command.cpp), the project version in
CMakeLists.txt, and bash itself running the completion script.

Usage: test_cli_help.py SINGULARIS SOURCE_DIR
"""
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402

EXE, SRC = sys.argv[1], sys.argv[2]
cli = CliCheck(EXE, "", "cli.help")
check = cli.check


def run(*args, stdin=None):
    return subprocess.run([EXE, *args], capture_output=True, text=True, timeout=120, input=stdin)


# The verbs the program lists.
top = run("--help")
check(top.returncode == 0, "singularis --help exits 0")
verbs = re.findall(r"^  ([a-z]+) +\S", top.stdout, re.M)
check(len(verbs) >= 10, f"singularis --help lists the verbs (got {verbs})")
no_args = run()
check(no_args.returncode == 2 and "usage: singularis" in no_args.stderr, "no verb: usage on stderr, exit 2")

# Options each verb's source reads (toolSecurity reads --keystore and --identity for the tools).
tool_security = {"keystore", "identity"}
SOURCES = {"list-controllers": ["controllers_command.cpp"],
           "topic": ["topic_command.cpp", "topic_echo.cpp", "topic_info.cpp", "topic_pub.cpp"]}
for verb in verbs:
    h = run(verb, "--help")
    check(h.returncode == 0, f"{verb} --help exits 0 (got {h.returncode}: {h.stderr.strip()})")
    check(h.stdout.startswith(f"usage: singularis {verb}"), f"{verb} --help starts with its usage")
    check(run(verb, "-h").stdout == h.stdout, f"{verb} -h is --help")
    # A verb with sub-verbs: its options are its sub-verbs' (singularis topic echo --help).
    subs = re.search(r"sub-verbs: ([a-z, -]+)", h.stdout)
    text_help = h.stdout
    if subs:
        for sub in [x.strip() for x in subs.group(1).split(",")]:
            hs = run(verb, sub, "--help")
            check(hs.returncode == 0 and hs.stdout.startswith(f"usage: singularis {verb} {sub}"), f"{verb} {sub} --help")
            text_help += hs.stdout
    files = SOURCES.get(verb, [f"{verb}_command.cpp"])
    paths = [os.path.join(SRC, "tools", "singularis", f) for f in files]
    if not all(os.path.exists(p) for p in paths):
        check(verb == "completion", f"{verb}: its source file is one of {files}")
        continue
    text = "".join(open(p).read() for p in paths)
    used = set(re.findall(r'args\.(?:has|get|getOr|getAll)\("([a-z0-9-]+)"', text))
    if "toolSecurity(args" in text:
        used |= tool_security
    if "domainOption(args" in text:  # --domain, else $SINGULARIS_DOMAIN_ID (args.cpp)
        used |= {"domain"}
    check(used, f"{verb}: found the options its source reads")
    for option in sorted(used):
        check(f"--{option}" in text_help, f"{verb} --help names --{option}, which {', '.join(files)} reads")

# Unknown options and verbs: exit 2, naming what is valid.
bad = run("deploy", "x.xml", "--bogus", "1")
check(bad.returncode == 2 and "unknown option --bogus" in bad.stderr and "--process" in bad.stderr,
      f"unknown option: exit 2, the valid ones named ({bad.stderr.strip()})")
twice = run("model", "--q", "0,0,0,0,0,0", "--q", "0,0,0,0,0,0")
check(twice.returncode == 2 and "given twice" in twice.stderr, f"an option given twice: exit 2 ({twice.stderr.strip()})")
verb = run("frobnicate")
check(verb.returncode == 2 and all(v in verb.stderr for v in verbs), "unknown verb: exit 2, every verb named")
neg = run("model", "--q", "-0.5,0,0,0,0,0", "--json")
check(neg.returncode == 0 and '"q"' in neg.stdout, f"a value starting with '-' is a value ({neg.stderr.strip()})")
eq = run("model", "--q=0,0,0,0,0,0", "--json")
check(eq.returncode == 0, "--name=value")

# --version: the project's version (CMakeLists.txt) and the middleware's.
ver = run("--version")
project = re.search(r"project\(singularis VERSION ([0-9.]+)", open(os.path.join(SRC, "CMakeLists.txt")).read()).group(1)
check(ver.returncode == 0 and ver.stdout.startswith(f"singularis {project}\n"), f"--version gives {project} ({ver.stdout!r})")
check("Fast DDS 2.9" in ver.stdout, "--version names Fast DDS 2.9")

# Exit status 1 when the work fails rather than the command line: a switch no deployment answers
# (domain 130 has no deployment), and an output that cannot be written.
sw = run("switch", "--activate", "paper", "--domain", "130", "--timeout", "0.5")
check(sw.returncode == 1 and "no deployment" in sw.stderr, f"switch with nobody to answer: exit 1 ({sw.stderr.strip()})")
with tempfile.TemporaryDirectory() as tmp:
    out = run("analyze", os.path.join(tmp, "missing.mcap"))
    check(out.returncode == 2, f"a recording that does not exist is bad input: exit 2 (got {out.returncode})")

# Bash completion, run by bash.
script = run("completion", "bash")
check(script.returncode == 0 and "complete -o filenames -F _singularis singularis" in script.stdout, "completion bash")
with tempfile.NamedTemporaryFile("w", suffix=".bash", delete=False) as f:
    f.write(script.stdout)
    completion = f.name


def complete(*words):
    line = " ".join(words)
    cmd = (f"source {completion}; COMP_WORDS=(singularis {line}); COMP_CWORD=${{#COMP_WORDS[@]}}; "
           "(( COMP_CWORD-- )); _singularis; printf '%s\\n' \"${COMPREPLY[@]}\"")
    r = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=30)
    return r.stdout.split()


try:
    check("deploy" in complete("dep"), "completion: dep -> deploy")
    check(set(complete("sim", "--fri")) == {"--friction", "--friction-compensation", "--friction-handling", "--friction-set"},
          f"completion: sim --fri ({complete('sim', '--fri')})")
    check(set(complete("sim", "--friction", "''")) == {"on", "off"},
          f"completion: sim --friction -> on off ({complete('sim', '--friction', chr(39) * 2)})")
    check("--process" in complete("deploy", "--pro"), "completion: deploy --pro -> --process")
    check("--help" in complete("record", "--"), "completion: every verb offers --help")
    check(complete("topic", "e") == ["echo"], f"completion: topic e -> echo ({complete('topic', 'e')})")
    check("--count" in complete("topic", "echo", "--co"), "completion: topic echo --co -> --count")
    check(set(complete("deploy", "x.xml", "--record", "r.mcap", "--log-time", "''")) == {"receive", "sim"},
          "completion: deploy --log-time -> receive sim")
    check(complete("check", "--foo") == [], "completion: an unknown verb offers nothing")
    # Names, never the placeholders of the help (FILE, NAME): scenarios, controllers, shipped
    # deployments, from the program itself (singularis completion names KIND).
    words = set()
    for line in (("sim", "--scenario", "''"), ("sim", "--controller", "''"), ("deploy", "''"), ("validate", "''"),
                 ("analyze", "x.mcap", "--scenario", "''"), ("record", "--deployment", "''")):
        words |= set(complete(*line))
    check(not words & {"FILE", "NAME", "FILE.xml", "N", "S"}, f"completion offers placeholders: {sorted(words)[:20]}")
    check("wrist-crossing" in complete("sim", "--scenario", "wri"), f"completion: sim --scenario wri ({complete('sim', '--scenario', 'wri')})")
    check("paper" in complete("sim", "--controller", "''"), "completion: sim --controller -> paper")
    check({"wrist-crossing", "wrist-crossing-split"} <= set(complete("deploy", "wrist-cr")),
          f"completion: deploy wrist-cr ({complete('deploy', 'wrist-cr')})")
    check("wrist-crossing" in complete("record", "--deployment", "wrist-cr"), "completion: record --deployment NAME")
finally:
    os.unlink(completion)

cli.finish()
