#!/usr/bin/env python3
"""With security, a deployment loads only the code the keystore's CA signed:

  test_plugin_signature.py EXE PROBE_SO FORGED_SO PROFILES DOMAIN

A secure deployment (one process, the probe plugin copied beside it, singularis_components, a
<plugin_dir>) on DDS domain DOMAIN. Checked: `security init` signs the manifest of each plugin it
may load into KEYSTORE/plugins/<lib>.manifest.p7s, which `openssl smime -verify` against the
keystore's CA certificate verifies and whose content is the manifest; `security check` verifies
them; the deployment runs. Then the probe copy is replaced by FORGED_SO (a forged note, an ELF
constructor that writes a marker file) beside a manifest that states its true digest, a forgery
that a plain deployment would load: the secure deploy refuses it naming both digests and the
signature, `security check` too, and the marker never appears. A missing signature and one made
by another keystore's CA are refused the same way; `security sign-plugins` signs the genuine
library again and the deployment runs.
"""
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402

exe, probe, forged, profiles, domain = sys.argv[1:6]

DEPLOYMENT = """<?xml version="1.0"?>
<deployment name="{name}" domain="{domain}" time_mode="lockstep" match_timeout="20">
  <profiles file="{profiles}"/>
  <plugin library="lib/libprobe.so"/>
  <plugin library="singularis_components"/>
  <plugin_dir path="plugins"/>
  <topic name="probe" type="ProbeSample"/>
  <security keystore="{keystore}"/>
  <process name="control" participant_profile="singularis_participant">
    <component type="probe_source" name="source">
      <trigger period="0.01"/>
      <param name="count" value="20"/>
      <output port="out" topic="probe" qos="event"/>
    </component>
  </process>
</deployment>
"""


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


with tempfile.TemporaryDirectory() as tmp:
    marker = os.path.join(tmp, "marker")
    os.environ["SINGULARIS_TEST_MARKER"] = marker
    cli = CliCheck(exe, "security", "plugin_guard.signature")
    check = cli.check
    os.mkdir(os.path.join(tmp, "lib"))
    os.mkdir(os.path.join(tmp, "plugins"))
    lib = os.path.join(tmp, "lib", "libprobe.so")
    shutil.copy(probe, lib)
    shutil.copy(probe + ".manifest.json", lib + ".manifest.json")

    def write(name, keystore):
        path = os.path.join(tmp, name + ".xml")
        with open(path, "w") as f:
            f.write(DEPLOYMENT.format(name=name, domain=domain, profiles=profiles, keystore=keystore))
        return path

    dep = write("secure", "ks")
    ks = os.path.join(tmp, "ks")

    def run(*args, timeout=120):
        return subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout)

    def deploy():
        return run("deploy", dep, "--domain", domain, "--duration", "0.5", "--quiet")

    def no_marker(what):
        check(not os.path.exists(marker), "%s: the forged library's constructor ran" % what)

    r = run("security", "init", dep)
    check(r.returncode == 0 and "created" in r.stdout and "2 plugins signed" in r.stdout,
          "security init: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
    components = None
    for name, source in [("libprobe.so", lib), ("libsingularis_components.so", None)]:
        sig = os.path.join(ks, "plugins", name + ".manifest.p7s")
        check(os.path.isfile(sig), "no signature %s: %s" % (sig, os.listdir(ks)))
        if not os.path.isfile(sig):
            continue
        # Independently: openssl verifies the signature against the keystore's CA, and the content
        # is a manifest whose digest is the library's.
        v = subprocess.run(["openssl", "smime", "-verify", "-in", sig, "-CAfile", os.path.join(ks, "ca.cert.pem"),
                            "-purpose", "any", "-text"], capture_output=True, text=True)
        check(v.returncode == 0 and "Verification successful" in v.stderr,
              "openssl smime -verify %s: exit %d, %r" % (sig, v.returncode, v.stderr))
        if v.returncode == 0:
            signed = json.loads(v.stdout)
            if source is not None:
                check(signed["sha256"] == sha256(source) and v.stdout.replace("\r\n", "\n") == open(source + ".manifest.json").read(),
                      "the signed content of %s is not the manifest of %s" % (sig, source))
            else:
                check(signed["library"] == name and len(signed["component_types"]) == 6,
                      "the signed manifest of the shipped plugin: %r" % signed.get("library"))
    r = run("security", "check", dep)
    check(r.returncode == 0 and "2 plugins signed" in r.stdout, "security check: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
    r = deploy()
    check(r.returncode == 0, "secure deploy, signed plugins: exit %d, %r" % (r.returncode, r.stderr[-2000:]))

    # A forgery: the forged library and a manifest stating its true digest.
    genuine_digest = sha256(lib)
    shutil.copy(lib, os.path.join(tmp, "genuine.so"))
    shutil.copy(forged, lib)
    manifest = json.load(open(probe + ".manifest.json"))
    manifest["sha256"] = sha256(lib)
    with open(lib + ".manifest.json", "w") as f:
        json.dump(manifest, f, indent=2)
    sig = os.path.join(ks, "plugins", "libprobe.so.manifest.p7s")
    r = deploy()
    check(r.returncode == 2 and ("plugin '%s' not loaded: its bytes have SHA-256 %s, not the %s that the keystore's CA "
                                 "signed (%s)" % (lib, sha256(lib), genuine_digest, sig)) in r.stderr,
          "secure deploy of a forgery: exit %d, %r" % (r.returncode, r.stderr[-2000:]))
    no_marker("secure deploy of a forgery")
    r = run("security", "check", dep)
    check(r.returncode == 1 and ("%s: signs the manifest of %s with SHA-256 %s, the file has %s" %
                                 (sig, lib, genuine_digest, sha256(lib))) in r.stderr,
          "security check of a forgery: exit %d, %r" % (r.returncode, r.stderr))
    no_marker("security check of a forgery")

    # The genuine library back, its signature gone: refused, naming the file to make.
    shutil.copy(os.path.join(tmp, "genuine.so"), lib)
    shutil.copy(probe + ".manifest.json", lib + ".manifest.json")
    os.rename(sig, sig + ".away")
    r = deploy()
    check(r.returncode == 2 and ("plugin '%s' not loaded: the deployment runs with security, and its manifest is not "
                                 "signed by the keystore's CA: %s: no signature of its manifest by the keystore's CA"
                                 % (lib, sig)) in r.stderr and "security sign-plugins" in r.stderr,
          "secure deploy without a signature: exit %d, %r" % (r.returncode, r.stderr[-2000:]))
    # A signature by another keystore's CA.
    other = write("other", "ks-other")
    r = run("security", "init", other)
    check(r.returncode == 0, "security init of another keystore: exit %d, %r" % (r.returncode, r.stderr))
    shutil.copy(os.path.join(tmp, "ks-other", "plugins", "libprobe.so.manifest.p7s"), sig)
    r = deploy()
    check(r.returncode == 2 and ("%s: its signature does not verify against the keystore's CA" % sig) in r.stderr,
          "secure deploy, a signature by another CA: exit %d, %r" % (r.returncode, r.stderr[-2000:]))
    # Signed again: it runs.
    r = run("security", "sign-plugins", dep)
    check(r.returncode == 0 and "signed the manifests of 2 plugins" in r.stdout,
          "security sign-plugins: exit %d, %r %r" % (r.returncode, r.stdout, r.stderr))
    r = deploy()
    check(r.returncode == 0, "secure deploy, signed again: exit %d, %r" % (r.returncode, r.stderr[-2000:]))
    no_marker("the whole run")
cli.finish()
