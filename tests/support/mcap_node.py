"""Shared by the tests that read a recording with the Node MCAP reader (tools/mcap-check/check.mjs,
built on Foxglove's @mcap/core) or a bridge client's JSON lines, and that read the recorder's
per-topic table."""
import json
import os
import re
import shutil
import subprocess


def recorder_table(stdout, late=False):
    """The recorder's per-topic table (record, deploy --record: topic, type, messages, MB, lost,
    late, writers): {topic: (messages, lost)}, or with late=True {topic: (messages, lost, late)}."""
    out = {}
    for line in stdout.splitlines():
        m = re.match(r"^(\S+)\s+(\S+::\S+)\s+(\d+)\s+([\d.]+)\s+(\d+)\s+(\d+)\s+(\d+)$", line.strip())
        if m:
            row = (int(m.group(3)), int(m.group(5)))
            out[m.group(1)] = row + (int(m.group(6)),) if late else row
    return out


def split_summary(lines):
    """JSON lines of which one is {"summary": ...}: (the others, decoded, in order; the summary or None)."""
    records, summary = [], None
    for line in lines:
        j = json.loads(line)
        if "summary" in j:
            summary = j["summary"]
        else:
            records.append(j)
    return records, summary


def node_decode(check, check_mjs, path, *options):
    """Every message of the MCAP file PATH decoded by the Node reader, and its summary; a failure
    (no node, no node_modules, a non-zero exit) is a failed check and gives (None, None)."""
    node = shutil.which("node")
    if node is None or not os.path.isdir(os.path.join(os.path.dirname(check_mjs), "node_modules")):
        check(False, "node or tools/mcap-check/node_modules missing: run tools/setup.sh")
        return None, None
    r = subprocess.run([node, check_mjs, path, *options], capture_output=True, text=True, timeout=300)
    check(r.returncode == 0, "the Node MCAP reader failed on %s: %s" % (path, r.stderr[-1500:]))
    if r.returncode != 0:
        return None, None
    return split_summary(r.stdout.splitlines())
