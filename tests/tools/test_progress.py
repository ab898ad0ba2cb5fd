#!/usr/bin/env python3
"""Progress on a terminal: deploy, record and replay rewrite one line a second on standard error
when it is a terminal (a pseudo-terminal here), and print none into a pipe or with --quiet.

Checked against the run's own end: deploy's progress names the busiest component and its cycles, which
never decrease and never exceed that component's cycles in the final report; record's messages never exceed
the total it prints at the end; replay's never exceed the messages it replays. Domains 131, 132.

Usage: test_progress.py SINGULARIS DEPLOY_DIR
"""
import os
import pty
import re
import select
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import CliCheck  # noqa: E402
from run_checks import copy_of  # noqa: E402

EXE, DEPLOY = sys.argv[1], os.path.abspath(sys.argv[2])
DOMAIN = 131
ERASE = "\r\x1b[K"
cli = CliCheck(EXE, "", "cli.progress")
check = cli.check


def run_on_terminal(args, timeout=180, stop_after=None):
    """Runs the program with standard error on a pseudo-terminal; returns (exit, stdout, stderr).
    stop_after: seconds after which SIGINT is sent (record)."""
    master, slave = pty.openpty()
    p = subprocess.Popen([EXE, *args], stdout=subprocess.PIPE, stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    err = b""
    start = time.monotonic()
    sent = False
    while True:
        if stop_after is not None and not sent and time.monotonic() - start > stop_after:
            p.send_signal(signal.SIGINT)
            sent = True
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the other side closed
                chunk = b""
            if not chunk and p.poll() is not None:
                break
            err += chunk
        elif p.poll() is not None:
            break
        if time.monotonic() - start > timeout:
            p.kill()
            break
    out = p.stdout.read().decode()
    p.wait()
    os.close(master)
    return p.returncode, out, err.decode(errors="replace")


def lines(err, verb):
    """The progress lines: each is written as ERASE + 'singularis VERB: ...' and ends where the next
    ERASE begins (no newline); the last ERASE clears the line for what follows."""
    out = []
    for chunk in err.split(ERASE)[1:]:
        text = chunk.split("\r")[0]
        if re.match(r"singularis %s: \d+ s\b" % verb, text):  # "N s, ...": elapsed seconds first
            out.append(text[len(f"singularis {verb}: "):])
    return out


with tempfile.TemporaryDirectory() as tmp:
    dep = copy_of(os.path.join(DEPLOY, "wrist-crossing-realtime-split.xml"), DEPLOY, tmp, scheduling=False, budgets=False)

    # ---- deploy on a terminal: a line a second, then the report ----
    rec = os.path.join(tmp, "run.mcap")
    rc, out, err = run_on_terminal(["deploy", dep, "--domain", str(DOMAIN), "--duration", "4", "--record", rec])
    check(rc == 0, f"deploy on a terminal: exit {rc}: {err[-2000:]}")
    shown = lines(err, "deploy")
    check(len(shown) >= 2, f"deploy: at least 2 progress lines in a 4 s run, got {len(shown)}: {err[:1500]!r}")
    # The line names the busiest component: its cycles never decrease and never pass its final report.
    named = [(m.group(1), int(m.group(2))) for l in shown for m in [re.search(r"(\S+) (\d+) cycles", l)] if m]
    check(len(named) >= 1, f"deploy: the progress names a component's cycles: {shown}")
    for component in {c for c, _ in named}:
        cycles = [n for c, n in named if c == component]
        check(cycles == sorted(cycles), f"deploy: {component}'s cycles never decrease: {cycles}")
        report = re.search(r"^\S+\s+%s\s+\S+\s+(\d+)\s" % re.escape(component), err, re.M)
        check(report is not None, f"deploy: the final report has {component}'s row: {err[-2000:]}")
        if report:
            check(max(cycles) <= int(report.group(1)), f"deploy: progress {max(cycles)} <= report {report.group(1)}")
    # The last line is erased before the report. (A process's own message during the run, such
    # as the metrics component's, lands after the progress line: the children share the terminal.)
    check(re.search(re.escape(ERASE) + r"singularis deploy: \S+ ended", err) is not None,
          "deploy: the line is erased before the report")

    # ---- deploy into a pipe, and with --quiet on a terminal: no progress ----
    r = subprocess.run([EXE, "deploy", dep, "--domain", str(DOMAIN + 1), "--duration", "2"], capture_output=True,
                       text=True, timeout=180)
    check(r.returncode == 0 and "\x1b[K" not in r.stderr and "\r" not in r.stderr,
          f"deploy into a pipe: no progress line (exit {r.returncode})")
    rc, out, err = run_on_terminal(["deploy", dep, "--domain", str(DOMAIN), "--duration", "2", "--quiet"])
    check(rc == 0 and "\x1b[K" not in err, f"deploy --quiet on a terminal: no progress (exit {rc}): {err[-500:]!r}")

    # ---- replay of the recording on a terminal ----
    rc, out, err = run_on_terminal(["replay", rec, "--topics", "joint_state", "--domain", str(DOMAIN + 1),
                                   "--wait-for-readers", "0"])
    check(rc == 0, f"replay: exit {rc}: {err[-1000:]}")
    total = re.search(r"(\d+) messages replayed", out)
    sent = [int(m.group(1)) for l in lines(err, "replay") for m in [re.search(r"(\d+) messages sent", l)] if m]
    check(total is not None and len(sent) >= 2, f"replay: progress lines during a 4 s replay: {sent}, {out!r}")
    if total and sent:
        check(sent == sorted(sent) and max(sent) <= int(total.group(1)), f"replay: sent {sent} <= {total.group(1)}")

    # ---- record on a terminal beside a replay ----
    out2 = os.path.join(tmp, "again.mcap")
    replayer = subprocess.Popen([EXE, "replay", rec, "--topics", "joint_state", "--domain", str(DOMAIN),
                                 "--wait-for-readers", "0"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rc, out, err = run_on_terminal(["record", "-o", out2, "--all", "--domain", str(DOMAIN)], stop_after=4)
    replayer.wait(timeout=120)
    check(rc == 0, f"record: exit {rc}: {err[-1000:]}")
    got = [int(m.group(1)) for l in lines(err, "record") for m in [re.search(r"(\d+) messages", l)] if m]
    final = re.search(r": (\d+) messages, (\d+) lost", out)
    check(final is not None and len(got) >= 2, f"record: progress lines: {got}, {out[-500:]!r}")
    if final and got:
        check(got == sorted(got) and max(got) <= int(final.group(1)), f"record: {got} <= {final.group(1)}")

cli.finish()
