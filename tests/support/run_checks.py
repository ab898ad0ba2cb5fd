"""Shared by the deployment tests and benchmarks that run real processes: JSON comparison, what a
process's stderr report says, whether a process has started its components, and a copy of a
shipped deployment without its real-time scheduling or its overload budgets, or with DDS Security."""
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


def absolutise(text, deploy_dir):
    """A shipped deployment's text with its relative profile, scenario and robot paths made
    absolute (so that a copy can live in a temporary directory)."""
    for sub in ("profiles/", "scenarios/", "robots/"):
        for attr in ('file="', 'value="'):
            text = text.replace(attr + sub, attr + os.path.join(deploy_dir, sub))
    return text


def copy_of(path, deploy_dir, tmp, scheduling=True, budgets=True, lease=None):
    """A copy of a shipped deployment (paths made absolute), without its <scheduling> and/or its
    <budget> elements.

    * scheduling=False: faults are injected under the normal scheduler. After a peer's death Fast
      DDS 2.9's shared-memory listener may spin (eProsima/Fast-DDS#2398); at FIFO 80 on a 2-core
      machine that starves every other test (a 1 s interprocess lock timeout then fails their
      writes) until the process has stopped. The deployment's <liveliness> goes too: the
      shipped 50 ms lease is stated for FIFO 80; under the normal scheduler the framework's
      default (0.25 s) applies.
    * budgets=False: a test whose subject is not timing (a signal, a switch, a recording) does not
      assert the deployment's overload budget, which is a timing figure: on a loaded test machine
      it may be exceeded. The budgets are tested by deploy.budget and measured by
      bench/deploy/load_figure.py.
    * lease="0.5": the deployment's <liveliness> lease (s) instead of the shipped one. A test of
      something else than detection (a refusal, a flood) on a 2-vCPU VM whose busy CPUs stall even
      FIFO 80 threads by ~100 ms (docs/realtime.md) would otherwise measure the machine: the
      shipped 50 ms lease then ends the run. Detection within the shipped lease is tested by
      deploy.faults and measured by bench/faults/detection.py."""
    with open(path) as fh:
        text = fh.read()
    if not scheduling:
        text = re.sub(r"\s*<scheduling [^>]*/>", "", text)
        text = re.sub(r"\s*<!--[^>]*liveliness section[^>]*-->", "", text)
        text = re.sub(r"\s*<liveliness [^>]*/>", "", text)
    if not budgets:
        text = re.sub(r"\s*<!--[^>]*budget[^>]*-->", "", text)
        text = re.sub(r"\s*<budget [^>]*/>", "", text)
    if lease is not None:
        text, n = re.subn(r'<liveliness lease="[^"]*"/>', '<liveliness lease="%s"/>' % lease, text)
        if n != 1:
            raise ValueError("%s: no <liveliness lease> to change (test bug)" % path)
    text = absolutise(text, deploy_dir)
    name = ("" if scheduling else "unscheduled-") + ("" if budgets else "nobudget-") + os.path.basename(path)
    out = os.path.join(tmp, name)
    with open(out, "w") as fh:
        fh.write(text)
    return out


def secured(path, deploy_dir, tmp, name, **kw):
    """copy_of() (keyword arguments as there) with <security keystore="ks-NAME"/> before its first
    process, written to tmp/NAME.xml (its keystore: tmp/ks-NAME), unless it has a <security> already."""
    with open(copy_of(path, deploy_dir, tmp, **kw)) as fh:
        text = fh.read()
    if "<security " not in text:
        i = text.index("  <process ")
        text = text[:i] + '  <security keystore="ks-%s"/>\n' % name + text[i:]
    out = os.path.join(tmp, name + ".xml")
    with open(out, "w") as fh:
        fh.write(text)
    return out


def unscheduled(path, deploy_dir, tmp):
    """copy_of() without the real-time scheduling: for fault injection."""
    return copy_of(path, deploy_dir, tmp, scheduling=False)
