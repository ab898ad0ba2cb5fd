#!/usr/bin/env python3
"""No code runs from a library that is not a Singularis component library, offered through the
command line:

  test_plugin_guard.py EXE EVIL_SO TOYS_SO PROBE_SO PROFILES DOMAIN FORGED_SO

EVIL_SO exports the two plugin symbols by hand but has no Singularis note (not built with
SINGULARIS_PLUGIN); FORGED_SO is the same with a forged note (the 28 bytes), and no manifest.
Their ELF constructors write the file named by SINGULARIS_TEST_MARKER, set for every process
started here. Checked: `singularis validate` of a file naming EVIL_SO as <plugin library> (exit 2,
the file named); FORGED_SO refused by validate and describe for want of a manifest; a copy of
FORGED_SO with a manifest that states its true digest (a perfect forgery: the probe plugin's
manifest) validated and described from that manifest with nothing of it run; a copy with another
library's manifest refused naming both digests; bad manifests refused naming file, line and field;
`deploy` of a copy of the probe plugin whose bytes changed after its manifest was made refused
before anything starts, naming the file and both digests; <plugin_dir> that does not exist or is
a file (exit 2); a genuine plugin validates; the help and the switch usage state the rule. Then against a running deployment (the probe plugin's source in a switch group, and
singularis_components for the JointState type; one process, realtime, on DOMAIN, with
<plugin_dir path="plugins"/>): `singularis switch --load --library` with EVIL_SO where it was
built (not declared: refused unopened, naming the path and the rule), a genuine plugin not declared
(refused the same way), a symlink in the declared directory to EVIL_SO (realpath outside: refused),
EVIL_SO copied into the declared directory (refused by the note check, the file named); then
TOYS_SO copied into the declared directory without its manifest (refused, unloaded), then with
it, loads a component, by path and by name. The marker file
never appears; the deployment ends cleanly on SIGINT.
"""
import hashlib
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

exe, evil, toys, probe, profiles, domain, forged = sys.argv[1:8]
NO_NOTE = "an ELF file without the Singularis component note: not built with SINGULARIS_PLUGIN"
NO_MANIFEST = "no manifest (the library has none beside it: rebuild or reinstall it)"


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()

DEPLOYMENT = """<?xml version="1.0"?>
<deployment name="plugin-guard" domain="{domain}" time_mode="realtime" match_timeout="10">
  <profiles file="{profiles}"/>
  <plugin library="{plugin}"/>
  <plugin library="singularis_components"/>
  <plugin_dir path="{plugin_dir}"/>
  <topic name="probe" type="ProbeSample"/>
  <topic name="spare" type="JointState"/>
  <operator participant="singularis/operator" load="true"/>
  <process name="control" participant_profile="singularis_participant">
    <component type="probe_source" name="source" group="g">
      <trigger period="0.01"/>
      <param name="count" value="1000000"/>
      <output port="out" topic="probe" qos="event"/>
    </component>
  </process>
</deployment>
"""

FRAGMENT = """<component type="toy_counter" name="{name}" group="g" state="inactive">
  <trigger period="0.01"/>
  <output port="out" topic="spare" qos="event"/>
</component>
"""

with tempfile.TemporaryDirectory() as tmp:
    # One marker for the validate runs, another for the deployment's process.
    marker = os.path.join(tmp, "marker-validate")
    os.environ["SINGULARIS_TEST_MARKER"] = marker
    cli = CliCheck(exe, "validate", "plugin_guard.cli")
    check, validate = cli.check, cli.run
    plugins = os.path.join(tmp, "plugins")
    os.mkdir(plugins)

    def write(name, text):
        path = os.path.join(tmp, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def deployment(name, plugin=probe, plugin_dir="plugins"):
        return write(name, DEPLOYMENT.format(domain=domain, profiles=profiles, plugin=plugin, plugin_dir=plugin_dir))

    def no_marker(what):
        check(not os.path.exists(marker), "%s: the library's constructor ran (%s exists)" % (what, marker))

    # validate: the library without the note is named and refused, nothing of it runs.
    r = validate(deployment("evil.xml", plugin=evil))
    check(r.returncode == 2 and ("plugin '%s' not loaded: %s" % (evil, NO_NOTE)) in r.stderr,
          "validate evil: exit %d, %r" % (r.returncode, r.stderr))
    no_marker("validate")
    # A forged note and no manifest: refused by validate and describe, nothing of it runs.
    r = validate(deployment("forged.xml", plugin=forged))
    check(r.returncode == 2 and ("plugin '%s' not loaded: %s.manifest.json: %s" % (forged, forged, NO_MANIFEST))
          in r.stderr, "validate forged: exit %d, %r" % (r.returncode, r.stderr))
    r = subprocess.run([exe, "describe", "--plugin", forged], capture_output=True, text=True)
    check(r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and
          ("plugin '%s' not loaded: %s.manifest.json: %s" % (forged, forged, NO_MANIFEST)) in r.stderr,
          "describe forged: exit %d, %r" % (r.returncode, r.stderr))
    no_marker("validate and describe of a forged note")
    # A perfect forgery: the forged library beside a manifest that states its true digest (the
    # probe plugin's manifest, so that the deployment's types and components are there). validate
    # and describe read the manifest; nothing of the library runs.
    forgery = shutil.copy(forged, os.path.join(tmp, "libforgery.so"))
    manifest = json.load(open(probe + ".manifest.json"))
    manifest["sha256"] = sha256(forgery)
    with open(forgery + ".manifest.json", "w") as f:
        json.dump(manifest, f, indent=2)
    r = validate(deployment("forgery.xml", plugin=forgery))
    check(r.returncode == 0 and "ok (1 process, 1 components)" in r.stdout and
          ("plugin '%s': described by its manifest, not loaded" % forgery) in r.stdout,
          "validate forgery: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
    r = subprocess.run([exe, "describe", "--plugin", forgery, "probe_source"], capture_output=True, text=True)
    check(r.returncode == 0 and r.stdout.startswith("probe_source (libforgery.so):"),
          "describe forgery: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
    no_marker("validate and describe of a forged manifest")
    # Another library's manifest beside it: refused, both digests named.
    mismatch = shutil.copy(forged, os.path.join(tmp, "libmismatch.so"))
    shutil.copy(probe + ".manifest.json", mismatch + ".manifest.json")
    r = validate(deployment("mismatch.xml", plugin=mismatch))
    check(r.returncode == 2 and ("plugin '%s' not loaded: its bytes are not the ones its manifest describes: %s.manifest.json:"
                                 % (mismatch, mismatch)) in r.stderr and
          ("gives SHA-256 %s, the file has %s (rebuild or reinstall it)" % (sha256(probe), sha256(mismatch))) in r.stderr,
          "validate mismatch: exit %d, %r" % (r.returncode, r.stderr))
    no_marker("validate of a mismatching manifest")
    # Bad manifests beside a genuine library: one message naming the manifest's file, line and field.
    good_text = open(probe + ".manifest.json").read()
    bad_cases = [
        ("truncated", good_text[:len(good_text) // 2], r":\d+:\d+: malformed JSON: "),
        ("missing", good_text.replace('"abi_version"', '"abi_versio"', 1), r":1: field 'abi_version': missing"),
        ("wrong type", good_text.replace('"bounded": true', '"bounded": "yes"', 1),
         r":\d+: field 'topic_types\[0\]\.bounded': expected a boolean, got a string"),
        ("huge", good_text + " " * (4 << 20), r": \d+ bytes, more than the 4194304 a manifest may have"),
    ]
    for i, (what, text, pattern) in enumerate(bad_cases):
        d = os.path.join(tmp, "bad%d" % i)
        os.mkdir(d)
        lib = shutil.copy(probe, os.path.join(d, "libprobe_copy.so"))
        with open(lib + ".manifest.json", "w") as f:
            f.write(text)
        r = validate(deployment("bad%d.xml" % i, plugin=lib))
        lines = [l for l in r.stderr.splitlines() if "not loaded" in l]
        check(r.returncode == 2 and len(lines) == 1 and re.search(re.escape(lib + ".manifest.json") + "(" + pattern + ")",
                                                                  lines[0]) is not None,
              "bad manifest (%s): exit %d, %r" % (what, r.returncode, r.stderr))
    # deploy: a copy of the probe plugin whose bytes changed after its manifest was made (appended
    # bytes) is refused before anything starts, naming the file and both digests.
    changed_dir = os.path.join(tmp, "changed")
    os.mkdir(changed_dir)
    changed = shutil.copy(probe, os.path.join(changed_dir, "libprobe_changed.so"))
    shutil.copy(probe + ".manifest.json", changed + ".manifest.json")
    with open(changed, "ab") as f:
        f.write(b"\0" * 64)
    t0 = time.monotonic()
    r = subprocess.run([exe, "deploy", deployment("changed.xml", plugin=changed), "--domain", domain, "--duration", "5"],
                       capture_output=True, text=True, timeout=120)
    check(r.returncode == 2 and ("plugin '%s' not loaded: its bytes are not the ones its manifest describes: %s.manifest.json:"
                                 % (changed, changed)) in r.stderr and
          ("gives SHA-256 %s, the file has %s" % (sha256(probe), sha256(changed))) in r.stderr and
          "started" not in r.stdout + r.stderr and time.monotonic() - t0 < 30,
          "deploy changed: exit %d, %.1f s, %r %r" % (r.returncode, time.monotonic() - t0, r.stdout, r.stderr))
    # <plugin_dir> must name a directory.
    r = validate(deployment("nodir.xml", plugin_dir="no_such_dir"))
    check(r.returncode == 2 and "plugin directory 'no_such_dir' (%s) does not exist" % os.path.join(tmp, "no_such_dir")
          in r.stderr, "plugin_dir missing: exit %d, %r" % (r.returncode, r.stderr))
    r = validate(deployment("filedir.xml", plugin_dir="evil.xml"))
    check(r.returncode == 2 and "plugin directory 'evil.xml' (%s) is not a directory" % os.path.join(tmp, "evil.xml")
          in r.stderr, "plugin_dir a file: exit %d, %r" % (r.returncode, r.stderr))
    # A genuine plugin validates.
    guard = deployment("guard.xml")
    r = validate(guard)
    check(r.returncode == 0 and "ok (1 process, 1 components)" in r.stdout,
          "validate genuine: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
    # The probe plugin lies outside the installation: described; the shipped plugin is loaded,
    # unless --manifests-only.
    check(("plugin '%s': described by its manifest, not loaded (it lies outside the installation)" % probe) in r.stdout
          and "libsingularis_components.so': described" not in r.stdout, "validate genuine: %r" % r.stdout)
    r = validate(guard, "--manifests-only")
    check(r.returncode == 0 and r.stdout.count("described by its manifest, not loaded (--manifests-only)") == 2,
          "validate --manifests-only: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))

    # The help and the switch usage state the rule.
    r = subprocess.run([exe, "switch", "--help"], capture_output=True, text=True)
    check(re.search(r"--library LIB +--load: the plugin library \(one of the deployment's <plugin> files or directly "
                    r"in one of its <plugin_dir>s\)", r.stdout) is not None, "switch --help: %r" % r.stdout)
    r = subprocess.run([exe, "switch", "stray"], capture_output=True, text=True)
    check(r.returncode == 2 and "(LIB: one of the deployment's <plugin> files, or a library directly in one of its "
          "<plugin_dir>s)" in r.stderr, "switch usage: exit %d, %r" % (r.returncode, r.stderr))

    def load(name, library, *extra):
        return subprocess.run([exe, "switch", "--load", write(name + ".xml", FRAGMENT.format(name=name)),
                               "--process", "control", "--library", library, "--domain", domain, "--timeout", "10", *extra],
                              capture_output=True, text=True)

    marker = os.path.join(tmp, "marker-deployment")
    os.environ["SINGULARIS_TEST_MARKER"] = marker
    components = os.path.join(os.path.dirname(os.path.realpath(exe)), "..", "lib", "libsingularis_components.so")
    dep = subprocess.Popen([exe, "deploy", guard, "--domain", domain, "--duration", "120", "--quiet"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(2.0)
        rule = "accepted are the deployment's <plugin> files and the files directly in its <plugin_dir>s"
        # Not declared: refused before anything reads it, the rule stated; the deployment's log
        # lists what it accepts.
        for what, library in [("evil where built", evil), ("genuine, not declared", toys)]:
            r = load("c1", library)
            check(r.returncode == 1 and "load refused" in r.stderr and
                  ("--library '%s' refused, not opened: %s" % (os.path.realpath(library), rule)) in r.stderr,
                  "%s: exit %d, %r" % (what, r.returncode, r.stderr))
            no_marker(what)
        r = load("c1", "no_such_library")
        check(r.returncode == 1 and "--library 'no_such_library' not found: " + rule in r.stderr,
              "not found: exit %d, %r" % (r.returncode, r.stderr))
        # A symlink in the declared directory: its realpath is outside.
        link = os.path.join(plugins, "libsymlinked.so")
        os.symlink(evil, link)
        r = load("c1", link)
        check(r.returncode == 1 and "--library '%s' refused, not opened" % os.path.realpath(evil) in r.stderr,
              "symlink: exit %d, %r" % (r.returncode, r.stderr))
        no_marker("symlink")
        os.unlink(link)
        # Declared directory: the rule lets it through, the note check refuses it unloaded.
        evil_copy = shutil.copy(evil, os.path.join(plugins, "libevil_copy.so"))
        r = load("c1", evil_copy)
        check(r.returncode == 1 and "load refused" in r.stderr and
              ("plugin '%s' not loaded: %s" % (os.path.realpath(evil_copy), NO_NOTE)) in r.stderr,
              "evil in the declared directory: exit %d, %r" % (r.returncode, r.stderr))
        no_marker("evil in the declared directory")
        # A genuine plugin copied into the declared directory without its manifest: refused, unloaded.
        toys_copy = shutil.copy(toys, os.path.join(plugins, os.path.basename(toys)))
        r = load("c1", toys_copy)
        check(r.returncode == 1 and "load refused" in r.stderr and
              ("plugin '%s' not loaded: %s.manifest.json: %s" % (toys_copy, toys_copy, NO_MANIFEST)) in r.stderr,
              "genuine without its manifest: exit %d, %r" % (r.returncode, r.stderr))
        # With it, it loads, by path, then by name (found there).
        shutil.copy(toys + ".manifest.json", toys_copy + ".manifest.json")
        r = load("c1", os.path.join(plugins, os.path.basename(toys)))
        check(r.returncode == 0 and "loaded 'c1' (deployment 'plugin-guard', process 'control'), inactive" in r.stdout,
              "genuine in the declared directory: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
        r = load("c2", "singularis_test_toys")
        check(r.returncode == 0 and "loaded 'c2'" in r.stdout,
              "genuine by name: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
        check(dep.poll() is None, "the deployment ended early: exit %s" % dep.poll())
    finally:
        dep.send_signal(signal.SIGINT)
        try:
            out, err = dep.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            dep.kill()
            out, err = dep.communicate()
    check(dep.returncode == 0, "deployment: exit %d, %r" % (dep.returncode, err[-3000:]))
    logged = "load request refused: --library '%s' refused, not opened: the deployment's <plugin> files: %s, %s; " \
             "its <plugin_dir>s: %s" % (os.path.realpath(evil), os.path.realpath(probe), os.path.realpath(components),
                                        os.path.realpath(plugins))
    check(logged in err, "the deployment's log: %r (expected %r)" % (err[-3000:], logged))
    no_marker("the whole run")
cli.finish()
