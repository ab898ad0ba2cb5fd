#!/usr/bin/env python3
"""Only the deployment commands the arm, with DDS Security (docs/security.md), end to end: real
keystores made by `singularis security init`, real processes, real attackers.

  test_security_cli.py EXE COMMANDER DEPLOY_DIR DOMAIN      (uses DOMAIN .. DOMAIN + 3)

  * security init: creates the documented layout (keys 0600), a second init changes nothing, a
    keystore that no longer matches the deployment is refused without --force and remade with it,
    a non-empty directory that is not a keystore is refused; security check agrees.
  * the lockstep split wrist crossing, secured, run undisturbed and then while two intruders write
    `torque` with the shipped QoS: an unauthenticated plain Fast DDS program (COMMANDER) and one
    authenticated as the keystore's recorder (which may read but not write): the intruders write
    nothing that anyone reads, the plant refuses 0 commands because none reaches it, and the
    metrics JSON equals the undisturbed run's exactly.
  * the recorder of `deploy --record` joins with the keystore's recorder identity: `analyze` of its
    file gives the live metrics exactly.
  * the secure controller swap (the shipped twin, normal scheduler): the operator identity's
    switch is done; the same switch from the recorder identity is refused by Fast DDS (its
    permissions do not allow the request topic), and from an unauthenticated client gets no
    answer; in each case the controllers stay as they were.
  * types on the wire: with the keystore, topic echo decodes joint_state with no plugin (its type
    learned from the encrypted singularis/types) and topic info says the type is known; without a
    keystore the type topic is not even seen.
  * clear failures before anything starts: a missing keystore, a deployment changed since its
    keystore was made, a tampered signed file: exit 1, one message naming the identity and the
    file, no process started.
"""
import filecmp
import json
import os
import re
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import counter, secured as secured_copy  # noqa: E402

exe, commander, deploy_dir, base = sys.argv[1], sys.argv[2], os.path.abspath(sys.argv[3]), int(sys.argv[4])
cli = CliCheck(exe, "security", "security.cli")
check = cli.check
profiles = os.path.join(deploy_dir, "profiles", "singularis-qos.xml")


def run(*args, timeout=240):
    r = subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout)
    return r.returncode, r.stdout, r.stderr


def secured(src, tmp, name, **kw):
    return secured_copy(os.path.join(deploy_dir, src), deploy_dir, tmp, name, **kw)


def intruder(domain, keystore=None, identity=None):
    args = [commander, str(domain), profiles, "lockstep_command"]
    if keystore:
        args += [keystore, identity]
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return p


def stop(p):
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=30)
    return out + err


with tempfile.TemporaryDirectory() as tmp:
    # ---- security init / check ----
    split = secured("wrist-crossing-split.xml", tmp, "split")
    ks = os.path.join(tmp, "ks-split")
    rc, out, err = run("security", "init", split)
    check(rc == 0 and "created" in out, "security init: %d %s %s" % (rc, out, err))
    for f in ("keystore.txt", "ca.cert.pem", "private/ca.key.pem", "governance.xml", "governance.p7s"):
        check(os.path.isfile(os.path.join(ks, f)), "keystore lacks " + f)
    for ident in ("process/plant", "process/estimation", "process/control", "tool/operator", "tool/recorder",
                  "tool/replayer"):
        for f in ("cert.pem", "key.pem", "permissions.xml", "permissions.p7s"):
            check(os.path.isfile(os.path.join(ks, ident, f)), "keystore lacks %s/%s" % (ident, f))
        mode = stat.S_IMODE(os.stat(os.path.join(ks, ident, "key.pem")).st_mode)
        check(mode == 0o600, "%s/key.pem has mode %o, expected 600" % (ident, mode))
    # Only the process hosting the controller may publish the command topic (its permissions file).
    with open(os.path.join(ks, "process/control/permissions.xml")) as fh:
        control_perm = fh.read()
    with open(os.path.join(ks, "process/plant/permissions.xml")) as fh:
        plant_perm = fh.read()
    pub = lambda t: re.search(r"<publish>.*?</publish>", t, re.S).group(0)  # noqa: E731
    check("<topic>torque</topic>" in pub(control_perm) and "<topic>torque</topic>" not in pub(plant_perm),
          "torque publish grants: control %s, plant %s" % (pub(control_perm), pub(plant_perm)))
    with open(os.path.join(ks, "tool/recorder/permissions.xml")) as fh:
        check("<publish>" not in fh.read(), "the recorder may publish")
    before = {f: os.stat(os.path.join(ks, f)).st_mtime_ns for f in ("ca.cert.pem", "process/plant/cert.pem")}
    rc, out, err = run("security", "init", split)
    check(rc == 0 and "up to date" in out, "second security init: %d %s %s" % (rc, out, err))
    check(before == {f: os.stat(os.path.join(ks, f)).st_mtime_ns for f in before}, "second init changed files")
    rc, out, err = run("security", "check", split)
    check(rc == 0 and "ok" in out, "security check: %d %s %s" % (rc, out, err))
    junk = os.path.join(tmp, "junk")
    os.makedirs(junk)
    open(os.path.join(junk, "notes.txt"), "w").write("mine\n")
    rc, out, err = run("security", "init", split, "--keystore", junk)
    check(rc == 2 and "not a Singularis keystore" in err and os.listdir(junk) == ["notes.txt"],
          "init into a foreign directory: %d %s %s %s" % (rc, out, err, os.listdir(junk)))

    # ---- the secure lockstep run, undisturbed and attacked ----
    m0, m1 = os.path.join(tmp, "m0.json"), os.path.join(tmp, "m1.json")
    rc, out, err = run("deploy", split, "--domain", str(base), "--metrics", m0)
    check(rc == 0 and os.path.isfile(m0), "undisturbed secure run: %d\n%s" % (rc, err))
    plain = intruder(base + 1)
    authed = intruder(base + 1, ks, "tool/recorder")
    time.sleep(1.0)
    rc, out, err = run("deploy", split, "--domain", str(base + 1), "--metrics", m1)
    plain_out, authed_out = stop(plain), stop(authed)
    check(rc == 0, "attacked secure run: %d\n%s" % (rc, err))
    check(counter(err, "foreign_commands") == 0, "foreign_commands: %s" % counter(err, "foreign_commands"))
    check("written 0" in plain_out, "the unauthenticated intruder wrote to a reader: " + plain_out)
    check("writer refused" in authed_out and "written 0" in authed_out,
          "the recorder identity could write torque: " + authed_out)
    check(os.path.isfile(m0) and os.path.isfile(m1) and filecmp.cmp(m0, m1, shallow=False),
          "the attacked run's metrics differ from the undisturbed run's")

    # ---- the recorder joins with its identity (deploy --record): the recording gives the live metrics ----
    rec, a_json = os.path.join(tmp, "secure.mcap"), os.path.join(tmp, "analyze.json")
    m2 = os.path.join(tmp, "m2.json")
    rc, out, err = run("deploy", split, "--domain", str(base + 3), "--metrics", m2, "--record", rec)
    check(rc == 0 and os.path.isfile(rec), "secure run with --record: %d\n%s" % (rc, err))
    rc, out, err = run("analyze", rec, "--json", a_json)
    check(rc == 0 and os.path.isfile(a_json) and os.path.isfile(m2) and json.load(open(a_json)) == json.load(open(m2)),
          "analyze of the secure recording differs from the live metrics: %d %s" % (rc, err))

    # ---- switches on the secure controller swap ----
    swap = secured("controller-swap-secure.xml", tmp, "swap", scheduling=False, budgets=False)
    swap_ks = os.path.join(tmp, re.search(r'keystore="([^"]+)"', open(swap).read()).group(1))
    rc, out, err = run("security", "init", swap)
    check(rc == 0, "security init (swap): %d %s %s" % (rc, out, err))
    d = base + 2
    # Long enough for the tools below on a loaded machine (the start's secure retries, then up to
    # 3 joins of each tool): ended by SIGINT after them. With 60 s, a loaded fresh-clone run's
    # topic echo found no writer three times in a row, the deployment over.
    dep = subprocess.Popen([exe, "deploy", swap, "--domain", str(d), "--duration", "600"], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    try:
        ok = None
        for _ in range(20):  # the deployment's start (with its secure-start retries)
            rc, out, err = run("switch", "--activate", "dls", "--domain", str(d), "--keystore", swap_ks,
                               "--timeout", "5", timeout=60)
            ok = (rc, out, err)
            if rc == 0:
                break
            time.sleep(1.0)
        check(ok[0] == 0, "operator switch: %d %s %s" % ok)
        rc, out, err = run("switch", "--activate", "paper", "--domain", str(d), "--keystore", swap_ks, "--identity",
                           "recorder", "--timeout", "3", timeout=60)
        check(rc != 0 and "permissions" in err, "recorder-identity switch: %d %s %s" % (rc, out, err))
        rc, out, err = run("switch", "--activate", "paper", "--domain", str(d), "--timeout", "3", timeout=60)
        check(rc != 0 and "no deployment" in err, "unauthenticated switch: %d %s %s" % (rc, out, err))
        # Types on the wire under DDS Security: with the keystore (the recorder identity), topic echo
        # decodes joint_state with no plugin, its type learned from the encrypted singularis/types;
        # without one, nothing of the deployment is seen, its types neither.
        # Each tool is a new participant joining a running secure deployment, the case in which Fast
        # DDS 2.9's handshake stalls most often (docs/security.md, Limits): made again up to 3 times,
        # as docs/security.md tells a user to, and as bridge.secure runs its tools again.
        check(dep.poll() is None, "the secure swap deployment ended before the tools joined it")
        for _ in range(3):
            rc, out, err = run("topic", "echo", "joint_state", "--count", "1", "--domain", str(d), "--keystore",
                               swap_ks, "--wait", "15", timeout=90)
            if rc == 0:
                break
        check(rc == 0 and '"stamp"' in out and '"q"' in out, "secure topic echo, the type learned: %d %s %s"
              % (rc, out[-500:], err[-1500:]))
        for _ in range(3):
            rc, out, err = run("topic", "info", "joint_state", "--domain", str(d), "--keystore", swap_ks, "--json",
                               "--wait", "5", timeout=60)
            if rc == 0:
                break
        info = json.loads(out) if rc == 0 else {}
        check(rc == 0 and info["types"][0]["known"] is True, "secure topic info: %d %s %s" % (rc, out[-500:], err[-500:]))
        rc, out, err = run("topic", "info", "singularis/types", "--domain", str(d), "--wait", "2", timeout=60)
        check(rc == 1, "without a keystore the type topic is seen: %d %s" % (rc, out[-500:]))
    finally:
        dep.send_signal(signal.SIGINT)
        _, derr = dep.communicate(timeout=120)
    check(dep.returncode == 0, "secure swap deployment: %d\n%s" % (dep.returncode, derr[-3000:]))
    # Exactly one switch happened (to dls): the refused ones changed nothing.
    check(re.search(r"^\S+\s+dls\s+active", derr, re.M) is not None and
          re.search(r"^\S+\s+paper\s+inactive", derr, re.M) is not None,
          "controllers after the switches:\n" + derr[-3000:])

    # ---- failures before anything starts ----
    def refused(path, what, *needles):
        rc, out, err = run("deploy", path, "--domain", str(base + 3), "--duration", "1")
        check(rc == 1 and all(n in err for n in needles) and "processes on domain" not in err,
              "%s: %d\n%s" % (what, rc, err))

    missing = os.path.join(tmp, "missing.xml")
    open(missing, "w").write(open(split).read().replace('keystore="ks-split"', 'keystore="ks-none"'))
    refused(missing, "missing keystore", "identity 'process/plant'", "ks-none", "not a Singularis keystore",
            "security init")
    changed = os.path.join(tmp, "changed.xml")
    # The region detector moved from process estimation to process control: the same graph, other grants.
    text = open(split).read()
    block = re.search(r'\n    <component type="region_detector" name="regions">.*?</component>', text, re.S).group(0)
    text = text.replace(block, "")
    text = re.sub(r'(<process name="control"[^>]*>)', lambda m: m.group(1) + block, text, count=1)
    open(changed, "w").write(text)
    rc, out, err = run("validate", changed)
    check(rc == 0, "the changed deployment does not validate (test bug): " + err)
    refused(changed, "changed deployment", "identity 'process/estimation'", "permissions.p7s",
            "the deployment changed")
    gov = os.path.join(ks, "governance.p7s")
    text = open(gov).read()
    open(gov, "w").write(text.replace("<allow_unauthenticated_participants>false", "<allow_unauthenticated_participants>true"))
    refused(split, "tampered governance", "governance.p7s", "does not verify")
    rc, out, err = run("security", "init", split)
    check(rc == 1 and "--force" in err, "init over a tampered keystore: %d %s %s" % (rc, out, err))
    rc, out, err = run("security", "init", split, "--force")
    check(rc == 0 and "remade" in out, "init --force: %d %s %s" % (rc, out, err))
    rc, out, err = run("security", "check", split)
    check(rc == 0, "check after --force: %d %s %s" % (rc, out, err))

cli.finish()
