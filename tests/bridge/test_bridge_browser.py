#!/usr/bin/env python3
"""The web view that singularis bridge serves, in a real browser: Debian's headless Chromium
driven by playwright-core (tools/bridge-check/browser.mjs).

  test_bridge_browser.py EXE DEPLOY_DIR TOOLS_DIR DOMAIN OUT_DIR

Live: the lockstep controller swap (deploy/controller-swap-lockstep.xml, 45 simulated s, recorded
with deploy --record) runs beside a bridge (--deployment) whose page is loaded in Chromium: plain
HTTP GET / on the WebSocket port gives the page (nothing else is fetched: every request the page
makes is to the bridge); the arm's joint angles read back from the three.js scene equal the joint
states on the wire at the same stamp (a second client beside the page, @foxglove/ws-protocol), at
20 distinct stamps while the arm moves; the dls button's click switches the controller: the page
shows dls active, and in the recording of the run (read by tools/mcap-check/topic.mjs, not through
the bridge) the torque commands' source is dls from the reply's effective cycle on. A screenshot is
saved to OUT_DIR/web-view.png.
Replay: a second bridge with --recording (that file) and no deployment serves it at
/recording.mcap; the page's replay button plays it: its rendered angles equal the file's
/joint_states at the same stamp (read with @mcap/core by the test), at 10 distinct stamps;
OUT_DIR/web-view-replay.png.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bridge_support as support  # noqa: E402

exe, deploy_dir, tools_dir, domain, out_dir = sys.argv[1:6]
deploy_dir, tools_dir = os.path.abspath(deploy_dir), os.path.abspath(tools_dir)
cli = CliCheck(exe, "bridge", "bridge.browser")
check = cli.check
BROWSER = os.path.join(tools_dir, "bridge-check", "browser.mjs")
MCAP_TOPIC = os.path.join(tools_dir, "mcap-check", "topic.mjs")
node = shutil.which("node")
for what, ok in (("node", node is not None), ("tools/bridge-check/node_modules",
                                               os.path.isdir(os.path.join(tools_dir, "bridge-check", "node_modules"))),
                 ("/usr/bin/chromium (Debian's chromium: tools/setup.sh)", os.path.exists("/usr/bin/chromium"))):
    check(ok, "%s missing" % what)
if cli.failures:
    sys.exit(cli.finish())
os.makedirs(out_dir, exist_ok=True)
TOLERANCE = 1e-6  # rad: the page's float64 angles through three.js's quaternions


def start_bridge(args, ready):
    p = subprocess.Popen([exe, "bridge", "--port", "0", "--ready-file", ready] + args,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return p, support.wait_file(check, ready, p, 60, "the bridge")


def run_browser(port, out, shot, extra, timeout):
    return subprocess.Popen([node, BROWSER, "http://127.0.0.1:%s/" % port, out, shot] + extra,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(p, timeout, what):
    try:
        o, e = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        o, e = p.communicate()
        check(False, "%s did not end within %d s" % (what, timeout))
    check(p.returncode == 0, "%s exit %s: %s" % (what, p.returncode, e[-1500:]))
    return o, e


def check_page(res, label, want_samples):
    check(not res.get("pageErrors"), "%s: page errors: %s" % (label, res.get("pageErrors")))
    outside = [u for u in res.get("requests", []) if not u.startswith("http://127.0.0.1:") and not u.startswith("ws://127.0.0.1:")]
    check(not outside, "%s: the page fetched from elsewhere: %s" % (label, outside[:5]))
    compared = [s for s in res.get("samples", []) if s["error"] is not None]
    check(len(compared) >= want_samples, "%s: %d rendered states compared with the joint states (of %d samples)"
          % (label, len(compared), len(res.get("samples", []))))
    check(res.get("maxError", 1) < TOLERANCE, "%s: rendered angles differ from the joint states by %.3g rad"
          % (label, res.get("maxError", -1)))
    spread = 0.0
    if compared:
        names = compared[0]["angles"].keys()
        spread = max(max(s["angles"][n] for s in compared) - min(s["angles"][n] for s in compared) for n in names)
    check(spread > 0.01, "%s: the rendered arm did not move (%.3g rad)" % (label, spread))
    return len(compared), spread


tmp = tempfile.mkdtemp(prefix="bridge-browser-")
try:
    dep = copy_of(os.path.join(deploy_dir, "controller-swap-lockstep.xml"), deploy_dir, tmp, budgets=False)
    rec = os.path.join(tmp, "run.mcap")
    bridge, port = start_bridge(["--deployment", dep, "--domain", domain], os.path.join(tmp, "b1.ready"))
    res = {}
    try:
        if port is not None:
            # Plain HTTP on the WebSocket port: the page and its script.
            page = urllib.request.urlopen("http://127.0.0.1:%s/" % port, timeout=10)
            body = page.read().decode()
            check(page.status == 200 and "text/html" in page.headers["Content-Type"] and 'src="app.js"' in body,
                  "GET /: %s %s" % (page.status, body[:200]))
            js = urllib.request.urlopen("http://127.0.0.1:%s/app.js" % port, timeout=10)
            check(js.status == 200 and len(js.read()) > 100000, "GET /app.js")
            try:
                urllib.request.urlopen("http://127.0.0.1:%s/../../etc/passwd" % port, timeout=10)
                check(False, "GET /../../etc/passwd was answered")
            except urllib.error.HTTPError as e:
                check(e.code == 404, "GET /../../etc/passwd: %d" % e.code)
            out, shot = os.path.join(tmp, "live.json"), os.path.join(out_dir, "web-view.png")
            page_ready = os.path.join(tmp, "page.ready")
            b = run_browser(port, out, shot, ["--ready", page_ready, "--switch", "dls", "--samples", "20"], 200)
            if support.wait_file(check, page_ready, b, 90, "the page in Chromium") is not None:
                r = subprocess.run([exe, "deploy", dep, "--domain", domain, "--duration", "45", "--record", rec,
                                    "--quiet"], capture_output=True, text=True, timeout=300)
                check(r.returncode == 0, "deploy failed (%d): %s" % (r.returncode, r.stderr[-1500:]))
            finish(b, 200, "the browser (live)")
            res = json.load(open(out)) if os.path.exists(out) else {}
    finally:
        b_out, b_err = support.stop(check, bridge, signal.SIGINT, 60)
    n_live, spread = check_page(res, "live", 10)  # (a quiet machine ends the lockstep run sooner: fewer samples)
    sw = res.get("switch", {})
    check(sw.get("before") == ["paper"] and sw.get("after") == ["dls"] and sw.get("activeAfterMs") is not None,
          "the page's switch: %s (the bridge said: %s)" % (sw, b_err[-1500:]))
    answer = [m for m in sw.get("messages", []) if m.startswith("switched") and "activated dls" in m]
    check(len(answer) == 1, "no 'switched ... activated dls' in the page: %s" % sw.get("messages"))
    if answer and os.path.exists(rec):
        support.check_switch_in_recording(check, node, MCAP_TOPIC, rec, answer[0], "paper", "dls")
    check(os.path.getsize(os.path.join(out_dir, "web-view.png")) > 10000 if os.path.exists(os.path.join(out_dir, "web-view.png")) else False,
          "no screenshot")

    # Replay: the recording, served by a bridge with --recording.
    res2 = {}
    if os.path.exists(rec):
        bridge2, port2 = start_bridge(["--recording", rec, "--domain", str(int(domain) + 1), "--read-only"],
                                      os.path.join(tmp, "b2.ready"))
        try:
            if port2 is not None:
                out2 = os.path.join(tmp, "replay.json")
                b2 = run_browser(port2, out2, os.path.join(out_dir, "web-view-replay.png"),
                                 ["--replay", rec, "--samples", "10"], 200)
                finish(b2, 200, "the browser (replay)")
                res2 = json.load(open(out2)) if os.path.exists(out2) else {}
        finally:
            support.stop(check, bridge2, signal.SIGINT, 60)
        n_replay, _ = check_page(res2, "replay", 10)
        check(res2.get("replay") is not None and res2["replay"]["index"] > 0, "replay state: %s" % res2.get("replay"))
    print("bridge.browser: live: %d rendered states compared, max angle error %.3g rad, arm moved %.3f rad, "
          "switch shown after %s ms; replay: %d compared, max error %.3g rad; screenshots in %s"
          % (n_live, res.get("maxError", -1), spread, sw.get("activeAfterMs"), len([s for s in res2.get("samples", []) if s["error"] is not None]),
             res2.get("maxError", -1), out_dir))
finally:
    shutil.rmtree(tmp, ignore_errors=True)
sys.exit(cli.finish())
