#!/usr/bin/env python3
"""Installable and relocatable, end to end.

  test_install.py BUILD_DIR SOURCE_DIR DOMAIN

1. `cmake --install BUILD_DIR --prefix P` into a temporary directory, then the tree is moved to
   another directory (so that nothing can depend on where it was installed);
2. no installed file contains the path of the source or the build tree (RUNPATH, compiled-in data
   paths, CMake package files);
3. the moved tree runs: `validate` and `sim` of a shipped scenario find the data beside the
   program; a shipped deployment runs (lockstep, 0.3 s) and writes its metrics;
4. a component plugin is built out of tree with find_package(singularis) against the moved tree
   (tests/install/out_of_tree: the test plugin of tests/plugin_types, with its own IDL type),
   installed into the moved tree's plugin directory (singularis_install_plugin) and deployed by
   the moved program naming it only by name: its check component must finish with every sample
   correct; `describe` with no --plugin lists its component types and the shipped plugin's;
5. installed deployments by name and from anywhere: `deploy wrist-crossing` (no path) runs the
   shipped file, and a copy of it made in another directory validates and runs (its profiles and
   scenario from the installation's share/singularis/deploy).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402

build, source, domain = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2]), int(sys.argv[3])
here = os.path.dirname(os.path.abspath(__file__))
cli = CliCheck("cmake", "install", "install")
check = cli.check


def run(cmd, timeout=600, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, **kw)


with tempfile.TemporaryDirectory(prefix="singularis-install-") as tmp:
    first = os.path.join(tmp, "first", "prefix")
    r = run(["cmake", "--install", build, "--prefix", first])
    check(r.returncode == 0, "cmake --install: exit %d, %s" % (r.returncode, r.stderr[-2000:]))
    prefix = os.path.join(tmp, "moved", "singularis")
    os.makedirs(os.path.dirname(prefix))
    shutil.move(first, prefix)
    for rel in ("bin/singularis", "lib/libsingularis_framework.so", "lib/libsingularis_components.so",
                "lib/cmake/singularis/singularisConfig.cmake", "include/singularis/framework/component.hpp",
                "include/singularis/msg/JointState.h", "share/singularis/idl/Common.idl",
                "share/singularis/deploy/wrist-crossing.xml", "share/singularis/deploy/robots/puma560.urdf",
                "share/singularis/deploy/schema/deployment.xsd"):
        check(os.path.exists(os.path.join(prefix, rel)), "not installed: " + rel)

    # Nothing installed names the trees it came from.
    needles = [source.encode(), build.encode()]
    for root, _, files in os.walk(prefix):
        for f in files:
            path = os.path.join(root, f)
            if os.path.islink(path):
                continue
            data = open(path, "rb").read()
            for n in needles:
                check(n not in data, "%s contains %s" % (os.path.relpath(path, prefix), n.decode()))

    exe = os.path.join(prefix, "bin", "singularis")
    env = {k: v for k, v in os.environ.items() if not k.startswith("SINGULARIS_")}
    data = os.path.join(prefix, "share", "singularis", "deploy")
    r = run([exe, "validate", os.path.join(data, "wrist-crossing.xml")], env=env)
    check(r.returncode == 0 and "ok" in r.stdout, "validate from the moved tree: %d %r %r" % (r.returncode, r.stdout, r.stderr))
    out = os.path.join(tmp, "sim.json")
    r = run([exe, "sim", "--scenario", "wrist-crossing", "--controller", "paper", "--json", out], env=env)
    check(r.returncode == 0 and json.load(open(out))["controller"] == "paper",
          "sim from the moved tree: %d %r" % (r.returncode, r.stderr))
    metrics = os.path.join(tmp, "deploy.json")
    r = run([exe, "deploy", os.path.join(data, "wrist-crossing.xml"), "--domain", str(domain), "--duration", "0.3",
             "--metrics", metrics], env=env)
    check(r.returncode == 0 and json.load(open(metrics))["scenario"] == "wrist-crossing",
          "deploy from the moved tree: %d %r" % (r.returncode, r.stderr[-2000:]))

    # A plugin built out of tree against the moved tree, then deployed by it.
    oot = os.path.join(tmp, "oot")
    r = run(["cmake", "-S", os.path.join(here, "out_of_tree"), "-B", oot, "-DCMAKE_BUILD_TYPE=Release",
             "-DCMAKE_PREFIX_PATH=" + prefix, "-DPROBE_DIR=" + os.path.join(source, "tests", "plugin_types")], env=env)
    check(r.returncode == 0, "configure out of tree: %s" % (r.stdout[-2000:] + r.stderr[-2000:]))
    r = run(["cmake", "--build", oot, "-j2"], env=env)
    check(r.returncode == 0, "build out of tree: %s" % (r.stdout[-3000:] + r.stderr[-2000:]))
    plugin = os.path.join(oot, "plugins", "libsingularis_test_probe.so")
    check(os.path.exists(plugin), "no plugin built")
    r = run(["cmake", "--install", oot, "--prefix", prefix], env=env)
    check(r.returncode == 0, "cmake --install of the out-of-tree plugin: %s" % (r.stdout[-1000:] + r.stderr[-1000:]))
    plugin_dir = os.path.join(prefix, "lib", "singularis", "plugins")
    for f in ("libsingularis_test_probe.so", "libsingularis_test_probe_msgs.so"):
        path = os.path.join(plugin_dir, f)
        check(os.path.exists(path), "not installed into the plugin directory: " + f)
        if os.path.exists(path):
            content = open(path, "rb").read()
            for n in needles + [oot.encode()]:
                check(n not in content, "%s contains %s" % (f, n.decode()))
    d = run([exe, "describe", "--json"], env=env)
    listed = sorted(t["type"] for t in json.loads(d.stdout)["component_types"]) if d.returncode == 0 else []
    check({"probe_source", "probe_check", "osc_controller", "ode_plant"} <= set(listed),
          "describe alone in the moved tree lists %r (%s)" % (listed, d.stderr[-500:]))
    dep = os.path.join(tmp, "probe-loop.xml")
    with open(dep, "w") as f:
        f.write("""<?xml version="1.0"?>
<deployment name="probe_loop" domain="0" time_mode="lockstep" match_timeout="10">
  <profiles file="%s/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_probe"/>
  <topic name="probe" type="ProbeSample"/>
  <process name="main" participant_profile="singularis_participant">
    <component type="probe_source" name="source">
      <trigger period="0.01"/>
      <param name="count" value="50"/>
      <output port="out" topic="probe" qos="event"/>
    </component>
    <!-- lockstep: each sample is a cycle of the data-triggered check (a realtime data trigger takes
         the latest, so a loaded machine could merge two samples into one cycle: 48 of 50). -->
    <component type="probe_check" name="check">
      <trigger inputs="in"/>
      <param name="expect" value="50"/>
      <input port="in" topic="probe" qos="event"/>
    </component>
  </process>
</deployment>
""" % (data,))
    r = run([exe, "deploy", dep, "--domain", str(domain), "--duration", "3"], env=env, timeout=120)
    rows = [l.split() for l in r.stdout.splitlines() + r.stderr.splitlines()]
    # The report's row of the check component: [process] component state cycles ...
    check_row = [row[row.index("check"):] for row in rows if "check" in row[:2] and len(row) > 3]
    check(r.returncode == 0, "deploy of the out-of-tree plugin: %d %r %r" % (r.returncode, r.stdout[-2000:], r.stderr[-2000:]))
    check(check_row and check_row[0][1] == "finished" and check_row[0][2] == "50",
          "the out-of-tree check component did not finish with 50 correct samples: %r" % (check_row,))

    # Installed deployments by name and from anywhere.
    metrics = os.path.join(tmp, "by-name.json")
    r = run([exe, "deploy", "wrist-crossing", "--domain", str(domain), "--duration", "0.3", "--metrics", metrics], env=env)
    check(r.returncode == 0 and json.load(open(metrics))["scenario"] == "wrist-crossing",
          "deploy wrist-crossing by name from the moved tree: %d %r" % (r.returncode, r.stderr[-1500:]))
    elsewhere = os.path.join(tmp, "elsewhere")
    os.makedirs(elsewhere)
    shutil.copy(os.path.join(data, "wrist-crossing.xml"), os.path.join(elsewhere, "mine.xml"))
    r = run([exe, "validate", os.path.join(elsewhere, "mine.xml")], env=env)
    check(r.returncode == 0, "a copy of a shipped deployment elsewhere: %d %r" % (r.returncode, r.stderr[-1500:]))
    metrics = os.path.join(tmp, "copy.json")
    r = run([exe, "deploy", os.path.join(elsewhere, "mine.xml"), "--domain", str(domain), "--duration", "0.3",
             "--metrics", metrics], env=env)
    check(r.returncode == 0 and os.path.exists(metrics), "deploy of the copy: %d %r" % (r.returncode, r.stderr[-1500:]))

cli.finish()
