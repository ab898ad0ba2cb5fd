"""Shared by the fuzz tests (tests/fuzz): run one case in a scratch directory of its own, bounded
by a timeout, and classify the outcome; collect the cases of a surface and report, per surface,
cases, crashes (a signal), hangs (the timeout), accepted bad inputs and files left behind.

A case is (name, argv, expect) where expect(result) returns None when the outcome is what a bad
input must give, else why not. Cases run in parallel (a thread pool of subprocesses: each case
is its own process and its own directory, so nothing is shared), in a fixed order of submission;
the seed of a surface's generator fixes the cases.
"""
import concurrent.futures
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time


class Result:
    def __init__(self, returncode, stdout, stderr, seconds, timed_out, created, changed):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr
        self.seconds, self.timed_out = seconds, timed_out
        self.created, self.changed = created, changed  # files that appeared / changed in the scratch dir

    @property
    def signal(self):
        return -self.returncode if self.returncode is not None and self.returncode < 0 else 0

    def lines(self):
        return [line for line in self.stderr.splitlines() if line.strip()]


def snapshot(root):
    """name -> (kind, size, mtime_ns) of every entry under root (not following symlinks)."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        for name in dirnames + filenames:
            p = os.path.join(dirpath, name)
            st = os.lstat(p)
            out[os.path.relpath(p, root)] = (st.st_mode & 0o170000, st.st_size, st.st_mtime_ns, st.st_rdev)
    return out


def run_case(argv, scratch, timeout, env=None, stop_after=None):
    """Runs argv with cwd = scratch. stop_after: a program that serves until stopped (record,
    bridge) is sent SIGINT after that many seconds and counts as having accepted its input."""
    before = snapshot(scratch)
    t0 = time.monotonic()
    p = subprocess.Popen(argv, cwd=scratch, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         errors="replace", env=env, start_new_session=True)
    timed_out = False
    limit = stop_after if stop_after is not None else timeout
    try:
        out, err = p.communicate(timeout=limit)
    except subprocess.TimeoutExpired:
        if stop_after is not None:
            p.send_signal(signal.SIGINT)
            try:
                out, err = p.communicate(timeout=timeout)
                # Still running when it should have refused: its input was accepted.
                return Result(p.returncode, out, err, time.monotonic() - t0, False, ["(ran until stopped)"], [])
            except subprocess.TimeoutExpired:
                pass
        timed_out = True
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
    after = snapshot(scratch)
    created = sorted(set(after) - set(before))
    changed = sorted(k for k in before if k in after and after[k] != before[k])
    return Result(p.returncode, out, err, time.monotonic() - t0, timed_out, created, changed)


class Surface:
    """The cases of one surface (cli, xml, urdf, scenario, mcap) and their tally."""

    def __init__(self, name, workers=None):
        self.name = name
        self.workers = workers or max(2, min(4, (os.cpu_count() or 2) * 2))
        self.cases = []  # (name, prepare, argv, expect, timeout, stop_after)
        self.failures = []
        self.tally = {"cases": 0, "crashes": 0, "hangs": 0, "accepted_bad": 0, "left_files": 0}

    def add(self, name, argv, expect, prepare=None, timeout=30, stop_after=None):
        """prepare(scratch) -> argv substitutions: called in the case's own scratch directory."""
        self.cases.append((name, prepare, argv, expect, timeout, stop_after))

    def _one(self, case):
        name, prepare, argv, expect, timeout, stop_after = case
        scratch = tempfile.mkdtemp(prefix="singularis-fuzz-")
        try:
            subs = prepare(scratch) if prepare else {}
            subs = dict(subs or {}, tmp=scratch)
            full = [a.format(**subs) if isinstance(a, str) else a for a in argv]
            r = run_case(full, scratch, timeout, stop_after=stop_after)
            r.subs = subs
            return name, full, r, expect(r) if not (r.timed_out or r.signal) else None
        finally:
            shutil.rmtree(scratch, ignore_errors=True)

    def run(self):
        with concurrent.futures.ThreadPoolExecutor(max_workers=self.workers) as pool:
            self.seconds = []
            for name, argv, r, why in pool.map(self._one, self.cases):
                self.tally["cases"] += 1
                self.seconds.append((r.seconds, name))
                shown = " ".join(argv)
                if r.timed_out:
                    self.tally["hangs"] += 1
                    self.failures.append("%s: HANG (no exit within the timeout): %s" % (name, shown))
                elif r.signal:
                    self.tally["crashes"] += 1
                    self.failures.append("%s: CRASH (signal %d): %s\n  %s" % (name, r.signal, shown, r.stderr[-600:]))
                else:
                    if why:
                        self.tally["accepted_bad"] += 1
                        self.failures.append("%s: ACCEPTED or unclear: %s\n  %s\n  exit %s, stderr %r" %
                                             (name, why, shown, r.returncode, r.stderr[-700:]))
                    left = [f for f in r.created if f != "(ran until stopped)"]
                    if left or r.changed:
                        self.tally["left_files"] += 1
                        self.failures.append("%s: files left or changed: %s %s: %s" % (name, left, r.changed, shown))
        return self

    def report(self):
        """Prints the failures and the one-line tally (also as JSON, for the docs); the exit status."""
        for f in self.failures:
            print("FAIL " + f)
        t = self.tally
        slow = sorted(getattr(self, "seconds", []), reverse=True)[:5]
        if slow:
            print("slowest: " + ", ".join("%s %.1f s" % (n, sec) for sec, n in slow))
        print("%s: %d cases, %d crashes, %d hangs, %d accepted bad inputs, %d left files" %
              (self.name, t["cases"], t["crashes"], t["hangs"], t["accepted_bad"], t["left_files"]))
        print("FUZZ-TALLY " + json.dumps(dict(t, surface=self.name)))
        return 1 if self.failures else 0


def refused_naming(*needles, status=2, one_line=True):
    """The expectation of a bad input: exit `status`, one line on stderr that names every needle."""
    def expect(r):
        if r.returncode != status:
            return "exit %s, expected %d" % (r.returncode, status)
        lines = r.lines()
        if one_line and len(lines) != 1:
            return "%d lines on stderr, expected one" % len(lines)
        text = "\n".join(lines)
        missing = [n for n in (x.format(**getattr(r, "subs", {})) for x in needles) if n not in text]
        if missing:
            return "the message does not name %s" % missing
        return None
    return expect
