"""Shared by the deployment tests and benchmarks that run real processes: JSON comparison, what a
process's stderr report says, whether a process has started its components, and a copy of a
shipped deployment without its real-time scheduling."""
import os
import re


def close(a, b, path=""):
    """Differences between two JSON values (numbers to 1e-9 relative)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = [] if set(a) == set(b) else ["%s: keys %s vs %s" % (path, sorted(a), sorted(b))]
        for k in set(a) & set(b):
            out += close(a[k], b[k], path + "." + k)
        return out
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return [] if abs(a - b) <= 1e-9 * max(1.0, abs(b)) else ["%s: %r vs %r" % (path, a, b)]
    return [] if a == b else ["%s: %r vs %r" % (path, a, b)]


def running(pid):
    """Whether the process has started its components: the thread of its shared executor, or of
    the plant (a periodic component has a thread of its own, named after it), exists."""
    try:
        for t in os.listdir("/proc/%d/task" % pid):
            with open("/proc/%d/task/%s/comm" % (pid, t)) as f:
                if f.read().strip() in ("executor", "plant"):
                    return True
    except OSError:
        pass
    return False


def reason(err, p):
    """The reason process `p` gives for its end ("process 'p': REASON"), or ''."""
    for line in err.splitlines():
        if line.startswith("process '%s': " % p):
            return line
    return ""


def counter(err, name):
    """A counter of the report's counter lines ("name N"), or None."""
    m = re.search(r"\b%s (\d+)" % name, err)
    return int(m.group(1)) if m else None


def unscheduled(path, deploy_dir, tmp):
    """A copy of a shipped deployment without its <scheduling> (paths made absolute). Faults are
    injected under the normal scheduler: after a peer's death Fast DDS 2.9's data-sharing listener
    may spin, and at FIFO 80 on a 2-core machine that starves every other test for seconds."""
    with open(path) as fh:
        text = fh.read()
    text = re.sub(r"\s*<scheduling [^>]*/>", "", text)
    for sub in ("profiles/", "scenarios/", "robots/"):
        for attr in ('file="', 'value="'):
            text = text.replace(attr + sub, attr + os.path.join(deploy_dir, sub))
    out = os.path.join(tmp, "unscheduled-" + os.path.basename(path))
    with open(out, "w") as fh:
        fh.write(text)
    return out
