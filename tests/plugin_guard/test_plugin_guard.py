#!/usr/bin/env python3
"""No code runs from a library that is not a Singularis component library, offered through the
command line:

  test_plugin_guard.py EXE EVIL_SO TOYS_SO PROBE_SO PROFILES DOMAIN

EVIL_SO exports the two plugin symbols by hand but has no Singularis note (not built with
SINGULARIS_PLUGIN); its ELF constructor writes the file named by SINGULARIS_TEST_MARKER, set for
every process started here. Checked: `singularis validate` of a file naming it as <plugin library>
(exit 2, the file named); <plugin_dir> that does not exist or is a file (exit 2); a genuine plugin
validates; the help and the switch usage state the rule. Then against a running deployment (the probe plugin's source in a switch group, and
singularis_components for the JointState type; one process, realtime, on DOMAIN, with
<plugin_dir path="plugins"/>): `singularis switch --load --library` with EVIL_SO where it was
built (not declared: refused unopened, naming the path and the rule), a genuine plugin not declared
(refused the same way), a symlink in the declared directory to EVIL_SO (realpath outside: refused),
EVIL_SO copied into the declared directory (refused by the note check, the file named); then
TOYS_SO copied into the declared directory loads a component, by path and by name. The marker file
never appears; the deployment ends cleanly on SIGINT.
"""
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

exe, evil, toys, probe, profiles, domain = sys.argv[1:7]
NO_NOTE = "an ELF file without the Singularis component note: not built with SINGULARIS_PLUGIN"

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
        # A genuine plugin from the declared directory loads, by path, then by name (found there).
        shutil.copy(toys, os.path.join(plugins, os.path.basename(toys)))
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
