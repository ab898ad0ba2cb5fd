#!/usr/bin/env python3
"""The plant accepts commands only from its deployment's own writers (components/framework/README.md,
"Who may write"), end to end: real processes, real DDS.

  test_foreign_cli.py EXE COMMANDER READER DEPLOY_DIR DOMAIN      (uses DOMAIN and DOMAIN + 1)

  * an intruder program (COMMANDER: plain Fast DDS, the shipped lockstep_command profile, source
    "controller") writes `torque` while the lockstep split wrist crossing runs: deploy exits 0, the
    plant reports foreign_commands > 0 (the report and the status topic), and the metrics JSON is
    exactly that of an undisturbed run of the same deployment.
  * a reader program outside the deployment (READER: plain Fast DDS, RELIABLE, KEEP_ALL with room
    for 16 samples, never taking one) subscribes to `torque`: the controller's lockstep writer,
    which waits for every reliable reader's acknowledgements, is stopped by it. The run fails
    loudly and within its bounds: a warning at match naming the reader's participant (GUID prefix)
    and the deployment, the controller's failure ("the readers did not acknowledge within 30 s"),
    exit 1. Only DDS Security keeps such a reader out (components/framework/README.md, "Who may
    write", the limits).

Not here: a second lockstep deployment running beside it on the same domain. The one-process wrist
crossing, 50x faster than real time, sends bursts of up to 256 samples per topic, which pushed the
split deployment's own samples out of its readers' histories (then the last 8) before they were
taken: the split run stalled (exit 1) though it applied none of the other's commands. With the
last 256 it was not tried again. See components/framework/README.md, "Who may write" (the limit).
"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of, counter  # noqa: E402

exe, commander, reader_exe = sys.argv[1], sys.argv[2], sys.argv[3]
deploy_dir, base = os.path.abspath(sys.argv[4]), int(sys.argv[5])
cli = CliCheck(exe, "deploy", "deploy.foreign_writers")
check = cli.check
profiles = os.path.join(deploy_dir, "profiles", "singularis-qos.xml")


def deploy(f, domain, metrics):
    r = subprocess.run([exe, "deploy", f, "--domain", str(domain), "--metrics", metrics], capture_output=True,
                       text=True, timeout=180)
    return r.returncode, r.stdout, r.stderr


def component_counter(err, component, name):
    """A counter of one component's counter line ("  plant: steps 6500, ... name N")."""
    m = re.search(r"^  %s: .*\b%s (\d+)" % (re.escape(component), name), err, re.M)
    return int(m.group(1)) if m else None


def foreign_column(err, component):
    """The 'foreign' column (the last one) of a component's row in the monitoring table."""
    m = re.search(r"^\S+\s+%s\s+(?:finished|active|inactive)\s.*?(\d+)\s*$" % re.escape(component), err, re.M)
    return int(m.group(1)) if m else None


with tempfile.TemporaryDirectory() as tmp:
    split = copy_of(os.path.join(deploy_dir, "wrist-crossing-split.xml"), deploy_dir, tmp)
    check('time_mode="lockstep"' in open(split).read(), "the split deployment is not lockstep")

    # ---- the undisturbed run ----
    base_json = os.path.join(tmp, "base.json")
    rc, out, err = deploy(split, base, base_json)
    check(rc == 0, "undisturbed split run: exit %d: %s" % (rc, err))
    check(component_counter(err, "plant", "foreign_commands") == 0,
          "undisturbed run: foreign_commands %r, expected 0: %s" % (component_counter(err, "plant", "foreign_commands"), err))

    # ---- an intruder program writes torque with the shipped QoS, as "controller" ----
    intruder = subprocess.Popen([commander, str(base + 1), profiles, "lockstep_command"], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
    check(intruder.stdout.readline().strip() == "ready", "the intruder did not start")
    hit_json = os.path.join(tmp, "hit.json")
    rc, out, err = deploy(split, base + 1, hit_json)
    time.sleep(0.5)  # the status of the run's end reaches the intruder
    intruder.terminate()
    iout, ierr = intruder.communicate(timeout=30)
    check(intruder.returncode == 0, "the intruder exited %r: %s" % (intruder.returncode, ierr))
    written = counter(iout, "written")
    refused = component_counter(err, "plant", "foreign_commands")
    print("intruder wrote %s commands; the plant refused %s; deploy exited %d" % (written, refused, rc))
    check(rc == 0, "disturbed run: exit %d: %s" % (rc, err))
    check(written is not None and written > 0, "the intruder wrote nothing: %s" % iout)
    check(refused is not None and refused > 0, "the plant reports foreign_commands %r: %s" % (refused, err))
    check(foreign_column(err, "plant") == refused,
          "the monitoring table's foreign column for the plant is %r, not %r: %s" % (foreign_column(err, "plant"), refused, err))
    # The count is the plant's at the first look (every 50 ms): "1 sample" under load (a CI failure).
    check(re.search(r"port 'cmd': refused \d+ samples? of topic 'torque' from writer GUID [0-9a-f.]+, "
                    r"not of deployment 'wrist-crossing-split'", err) is not None,
          "no warning about the refused commands: %s" % err)
    status = re.search(r"^status plant/plant foreign_samples (\d+)$", iout, re.M)
    check(status is not None and int(status.group(1)) == refused,
          "the status topic says %r for the plant, the report %r: %s" % (status and status.group(1), refused, iout))
    if rc == 0:
        check(json.load(open(hit_json)) == json.load(open(base_json)),
              "the metrics of the disturbed run differ from the undisturbed run's")

    # ---- a reader outside the deployment that never acknowledges ----
    reader = subprocess.Popen([reader_exe, str(base), "torque"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = reader.stdout.readline().strip()
        check(line.startswith("ready "), "the foreign reader did not start: %r" % line)
        prefix = line[len("ready "):]
        rc, out, err = deploy(split, base, os.path.join(tmp, "stalled.json"))
    finally:
        reader.terminate()
        try:
            rout, rerr = reader.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            reader.kill()
            rout, rerr = reader.communicate(timeout=30)
            check(False, "the foreign reader did not end within 30 s of SIGTERM")
    check(reader.returncode == 0 and "matched " in rout, "the foreign reader exited %r: %s %s" % (reader.returncode, rout, rerr))
    check(rc == 1, "a reader that never acknowledges: deploy exited %d, expected 1: %s" % (rc, err))
    check(re.search(r"singularis: warning: process 'control' component 'controller' port 'cmd': \d+ reliable readers of topic "
                    r"'torque' matched, the deployment declares \d+ .*; reader %s\.[0-9a-f.]+ of participant .*, not of "
                    r"deployment 'wrist-crossing-split'" % re.escape(prefix), err) is not None,
          "no warning naming the foreign reader %s: %s" % (prefix, err))
    check("port 'cmd': the readers did not acknowledge within 30 s" in err,
          "the controller's failure does not say that its readers did not acknowledge: %s" % err)

cli.finish()
