#!/usr/bin/env python3
"""An output is written only to a regular file, by every verb that writes one:

  test_output_files.py EXE SOURCE_DIR

In a temporary directory a scratch device node is made with mknod (c 1 3, what /dev/null is: the
real /dev/null is never touched), beside a FIFO, a directory and a symlink to the device. Each
verb that writes a file is given the device as its output (plant --csv; sim --csv, --json,
--markdown; analyze --csv, --json; record -o and --recover; deploy --metrics and --record;
topic hz --times; security init --keystore and --force on a directory that is not a keystore;
validate of a deployment whose metrics component writes its result file there;
tools/plot_figures.py --out with a figure name taken by the device): each exits 2 with one line
naming the file and what it is, the device is still the same device, and nothing else appears in
the directory. plant --csv is also given the FIFO, the directory and the symlink; record
--recover with -o is refused without rewriting the file. Then the same verbs given regular files
write them (the rule refuses nothing it should accept).
"""
import os
import shutil
import stat
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402

exe, src = sys.argv[1:3]
deploy = os.path.join(src, "deploy")
cli = CliCheck(exe, "", "cli.output_files")
check = cli.check


def run(*args, timeout=120):
    return subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout)


with tempfile.TemporaryDirectory(prefix="singularis-outputs-") as tmp:
    null = os.path.join(tmp, "null")
    try:
        os.mknod(null, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except PermissionError:
        print("FAIL: mknod needs root (CAP_MKNOD): this test makes a scratch device node")
        sys.exit(1)
    fifo = os.path.join(tmp, "fifo")
    os.mkfifo(fifo)
    directory = os.path.join(tmp, "dir")
    os.mkdir(directory)
    link = os.path.join(tmp, "link")
    os.symlink(null, link)
    rdev = os.stat(null).st_rdev
    before = sorted(os.listdir(tmp))

    def unchanged(what):
        st = os.lstat(null)
        check(stat.S_ISCHR(st.st_mode) and st.st_rdev == rdev, "%s: the device node was replaced" % what)
        check(stat.S_ISFIFO(os.lstat(fifo).st_mode) and os.path.isdir(directory) and os.path.islink(link),
              "%s: the FIFO, directory or symlink changed" % what)
        now = sorted(os.listdir(tmp))
        check(now == before, "%s: the directory changed: %s -> %s" % (what, before, now))
        check(os.listdir(directory) == [], "%s: something was written into the directory" % what)

    def refused(what, r, path, kind="a character device", status=2):
        lines = r.stderr.strip().splitlines()
        check(r.returncode == status, "%s: exit %d (expected %d), stderr %r" % (what, r.returncode, status, r.stderr))
        check(len(lines) == 1 and path in lines[0] and kind in lines[0],
              "%s: expected one line naming %s and '%s', got %r" % (what, path, kind, r.stderr))
        unchanged(what)

    q0 = "0,0,0,0,0,0"
    plant = ["plant", "--q0", q0, "--duration", "0.01"]
    for path, kind in [(null, "is a character device"), (fifo, "is a FIFO"), (directory, "is a directory"),
                       (link, "is a symlink to a character device")]:
        refused("plant --csv %s" % os.path.basename(path), run(*plant, "--csv", path), path, kind)
    one = ["sim", "--scenario", "wrist-hold", "--controller", "osc"]
    for opt in ["--csv", "--json"]:
        refused("sim %s" % opt, run(*one, opt, null), null)
    refused("sim --compare --markdown", run("sim", "--compare", "--scenarios", "wrist-hold", "--controllers", "osc",
                                            "--markdown", null), null)
    # analyze: the outputs are checked before the recording is read.
    recording = os.path.join(tmp, "no-such.mcap")
    for opt in ["--csv", "--json"]:
        refused("analyze %s" % opt, run("analyze", recording, opt, null), null)
    refused("record -o", run("record", "-o", null, "--domain", "169"), null)
    refused("record --recover DEVICE", run("record", "--recover", null), null)
    refused("deploy --metrics", run("deploy", os.path.join(deploy, "wrist-hold.xml"), "--metrics", null), null)
    refused("deploy --record", run("deploy", os.path.join(deploy, "wrist-hold.xml"), "--record", null), null)
    refused("topic hz --times", run("topic", "hz", "joint_state", "--times", null, "--domain", "169"), null)
    refused("security init --keystore DEVICE",
            run("security", "init", os.path.join(deploy, "controller-swap-secure.xml"), "--keystore", null), null)
    # The metrics component's result file, named in the deployment: refused by validate.
    with open(os.path.join(deploy, "wrist-hold.xml")) as f:
        text = f.read()
    at = text.index('<component type="metrics" name="metrics">')
    at = text.index("/>", text.index("<trigger", at)) + 2
    text = text[:at] + '\n      <param name="file" value="%s"/>' % null + text[at:]
    text = text.replace('file="profiles/', 'file="%s/profiles/' % deploy).replace(
        'value="scenarios/', 'value="%s/scenarios/' % deploy)
    xml_dir = tempfile.mkdtemp(prefix="singularis-outputs-xml-")
    try:
        xml = os.path.join(xml_dir, "result-device.xml")
        with open(xml, "w") as f:
            f.write(text)
        r = run("validate", xml)
        check(r.returncode == 2 and "result file" in r.stderr and null in r.stderr and
              "is a character device" in r.stderr, "validate result file: exit %d, %r" % (r.returncode, r.stderr))
        unchanged("validate result file")
        r = run("deploy", xml, "--duration", "0.1", "--domain", "169")
        check(r.returncode == 2 and "result file" in r.stderr, "deploy result file: exit %d, %r" %
              (r.returncode, r.stderr[-2000:]))
        unchanged("deploy result file")
    finally:
        shutil.rmtree(xml_dir)
    # plot_figures: a figure's name taken by a device node.
    out_dir = tempfile.mkdtemp(prefix="singularis-outputs-figures-")
    try:
        fig_null = os.path.join(out_dir, "figure5-wrist-crossing.png")
        os.mknod(fig_null, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        r = subprocess.run([sys.executable, os.path.join(src, "tools", "plot_figures.py"), "--sim", exe, "--only",
                            "figure5", "--out", out_dir], capture_output=True, text=True, timeout=300)
        check(r.returncode == 2 and fig_null in r.stderr and "a device" in r.stderr,
              "plot_figures --out: exit %d, %r" % (r.returncode, r.stderr[-1500:]))
        check(stat.S_ISCHR(os.lstat(fig_null).st_mode) and sorted(os.listdir(out_dir)) == ["figure5-wrist-crossing.png"],
              "plot_figures: the device or the directory changed: %s" % os.listdir(out_dir))
    finally:
        shutil.rmtree(out_dir)

    # security init --force on a directory that is not a keystore: refused, its files kept.
    notks = os.path.join(tmp, "notks")
    os.mkdir(notks)
    with open(os.path.join(notks, "mine.txt"), "w") as f:
        f.write("mine\n")
    r = run("security", "init", os.path.join(deploy, "controller-swap-secure.xml"), "--keystore", notks, "--force")
    check(r.returncode == 2 and "not a Singularis keystore" in r.stderr and os.listdir(notks) == ["mine.txt"],
          "security init --force on a plain directory: exit %d, %r, %s" % (r.returncode, r.stderr, os.listdir(notks)))
    # On a keystore: --force remakes it and removes only what it made (a user's files stay).
    ks = os.path.join(tmp, "ks")
    secure = os.path.join(deploy, "controller-swap-secure.xml")
    r = run("security", "init", secure, "--keystore", ks)
    check(r.returncode == 0, "security init: exit %d, %r" % (r.returncode, r.stderr))
    with open(os.path.join(ks, "ca.cert.pem")) as f:
        old_ca = f.read()
    for rel in ["notes.txt", os.path.join("process", "mine.txt"), os.path.join("private", "backup.key")]:
        with open(os.path.join(ks, rel), "w") as f:
            f.write("user's\n")
    r = run("security", "init", secure, "--keystore", ks, "--force")
    check(r.returncode == 0 and "remade" in r.stdout, "security init --force: exit %d, %r" % (r.returncode, r.stderr))
    for rel in ["notes.txt", os.path.join("process", "mine.txt"), os.path.join("private", "backup.key")]:
        check(os.path.isfile(os.path.join(ks, rel)), "security init --force removed the user's %s" % rel)
    with open(os.path.join(ks, "ca.cert.pem")) as f:
        check(f.read() != old_ca, "security init --force did not make a new CA")
    check(stat.S_IMODE(os.stat(os.path.join(ks, "private")).st_mode) == 0o700, "private/ is not 0700")
    r = run("security", "check", secure, "--keystore", ks)
    check(r.returncode == 0, "security check after --force: exit %d, %r" % (r.returncode, r.stderr))
    # A manifest that names an identity outside the keystore is not believed.
    with open(os.path.join(ks, "keystore.txt"), "a") as f:
        f.write("identity process/../../victim\n")
    victim = os.path.join(tmp, "victim")
    os.mkdir(victim)
    with open(os.path.join(victim, "cert.pem"), "w") as f:
        f.write("not the keystore's\n")
    r = run("security", "init", secure, "--keystore", ks, "--force")
    check(r.returncode == 2 and os.path.isfile(os.path.join(victim, "cert.pem")),
          "security init --force with a forged manifest: exit %d, %r" % (r.returncode, r.stderr))
    shutil.rmtree(ks)
    shutil.rmtree(victim)
    shutil.rmtree(notks)

    # record --recover F -o X: refused, F not rewritten.
    cut = os.path.join(tmp, "cut.mcap")
    with open(cut, "wb") as f:
        f.write(b"\x89MCAP0\r\n" + b"\x00" * 64)
    with open(cut, "rb") as f:
        cut_bytes = f.read()
    r = run("record", "--recover", cut, "-o", os.path.join(tmp, "other.mcap"))
    with open(cut, "rb") as f:
        check(r.returncode == 2 and f.read() == cut_bytes and not os.path.exists(os.path.join(tmp, "other.mcap")),
              "record --recover F -o X: exit %d, %r" % (r.returncode, r.stderr))
    os.unlink(cut)

    # What the rule accepts: regular files (new, and replaced), and a symlink to a regular file
    # (its target written, the link kept).
    out = os.path.join(tmp, "out.csv")
    r = run(*plant, "--csv", out)
    check(r.returncode == 0 and os.path.getsize(out) > 0, "plant --csv new file: exit %d, %r" % (r.returncode, r.stderr))
    target = os.path.join(tmp, "target.csv")
    with open(target, "w") as f:
        f.write("old\n")
    to_target = os.path.join(tmp, "to-target.csv")
    os.symlink(target, to_target)
    r = run(*plant, "--csv", to_target, "--overwrite")
    with open(target) as f:
        check(r.returncode == 0 and os.path.islink(to_target) and f.read().startswith("t,q1"),
              "plant --csv through a symlink: exit %d, %r" % (r.returncode, r.stderr))
    js = os.path.join(tmp, "m.json")
    r = run(*one, "--json", js)
    check(r.returncode == 0 and os.path.getsize(js) > 0, "sim --json: exit %d, %r" % (r.returncode, r.stderr[-500:]))
    leftovers = [n for n in os.listdir(tmp) if ".partial-" in n]
    check(not leftovers, "temporary files left: %s" % leftovers)
cli.finish()
