"""Shared by the bridge tests: waiting for a ready file, stopping a process with a signal, the
bridge's summary table, the Node client's output. `check` is the test's CliCheck.check."""
import json
import os
import re
import subprocess
import time

from mcap_node import split_summary  # tests/support, on the path of the tests that import this


def wait_file(check, path, proc, timeout, what):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if os.path.exists(path) and open(path).read().strip():
            return open(path).read().strip()
        if proc.poll() is not None:
            check(False, "%s exited (%s) before it was ready: %s" % (what, proc.returncode, proc.stderr.read()[-1500:]))
            return None
        time.sleep(0.05)
    check(False, "%s not ready within %d s" % (what, timeout))
    return None


def summary_counts(stdout):
    """The bridge's per-topic table: {topic: (received, sent, dropped)}, and its summary line."""
    table = {}
    for line in stdout.splitlines():
        m = re.match(r"^(\S+)\s+(singularis::msg::\S+)\s+(\d+)\s+(\d+)\s+(\d+)$", line.strip())
        if m:
            table[m.group(1)] = (int(m.group(3)), int(m.group(4)), int(m.group(5)))
    last = re.search(r"singularis bridge: (\d+) clients?, (\d+) messages sent, (\d+) dropped", stdout)
    return table, last


def read_jsonl(path):
    """The Node client's output file: (its messages, its summary or None)."""
    with open(path) as fh:
        return split_summary(fh)


def stop(check, proc, sig, timeout):
    proc.send_signal(sig)
    try:
        return proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        check(False, "%s did not end within %d s of signal %d" % (proc.args[:2], timeout, sig))
        return out, err


def check_against_recording(check, node, mcap_check, rec, received, summary, table, loop, exact=False):
    """What a Node client (tools/bridge-check) received from a bridge, against the recording of the
    same run (read by tools/mcap-check): every loop topic advertised, every channel cdr/omgidl with
    the recording's schema name and text; every received message of a loop topic has the bytes and
    the decoded sample of the recorded message with the same stamp; per loop topic the bridge took
    at most what the recorder has (exactly, with `exact`: reliable readers), sent + dropped ==
    taken (<= with `exact`: a few may have come before the subscription), the client got exactly
    `sent` and at least a tenth of the recorded messages. `received`, `summary`: read_jsonl() of the
    client's output; `table`: summary_counts() of the bridge's. Returns (loop messages received,
    loop messages recorded)."""
    r = subprocess.run([node, mcap_check, rec, "--bytes"], capture_output=True, text=True, timeout=300)
    check(r.returncode == 0, "mcap-check failed: %s" % r.stderr[-1500:])
    recorded, rec_schema = {}, {}
    for line in r.stdout.splitlines():
        j = json.loads(line)
        if "channel" in j:
            rec_schema[j["channel"]["topic"]] = j["channel"]
        elif "message" in j:
            stamp = j["message"].get("stamp") if isinstance(j["message"], dict) else None
            key = json.dumps(stamp, sort_keys=True)
            recorded.setdefault(j["topic"], {}).setdefault(key, []).append((j["bytes"], j["message"]))
    chan = {c["topic"]: c for c in summary["channels"]}
    for t in loop:
        check(t in chan, "topic %s not advertised (advertised: %s)" % (t, sorted(chan)))
        check(t in rec_schema, "topic %s not in the recording" % t)
    # Every channel: cdr, omgidl (the robot's derived channels: ros2msg; the client parsed it), the
    # recording's schema name and text.
    for t, c in chan.items():
        expected = "ros2msg" if t in ("/robot_description", "/joint_states", "/tf") else "omgidl"
        check(c["encoding"] == "cdr" and c["schemaEncoding"] == expected, "channel %s: %s" % (t, c))
        if t in rec_schema:
            check(c["schemaName"] == rec_schema[t]["schemaName"] and c["schema"] == rec_schema[t]["schema"],
                  "channel %s: schema %s differs from the recorded %s" % (t, c["schemaName"],
                                                                      rec_schema[t]["schemaName"]))

    # Every received message of a loop topic equals the recorded message of the same topic and
    # stamp (the framework's own topics, heartbeats and process states, are stamped with their
    # own counters and also published before and after the recorder's lifetime: not compared).
    per_topic, mismatched, unmatched, first_bad = {}, 0, 0, None
    for m in received:
        per_topic[m["topic"]] = per_topic.get(m["topic"], 0) + 1
        if m["topic"] not in loop:
            continue
        stamp = m["message"].get("stamp") if isinstance(m["message"], dict) else None
        candidates = recorded.get(m["topic"], {}).get(json.dumps(stamp, sort_keys=True), [])
        if not candidates:
            unmatched += 1
            first_bad = first_bad or ("no recorded %s with stamp %s" % (m["topic"], stamp))
        elif (m["bytes"], m["message"]) not in candidates:
            mismatched += 1
            first_bad = first_bad or ("%s stamp %s: bytes or decoded sample differ" % (m["topic"], stamp))
    check(mismatched == 0 and unmatched == 0,
          "%d received messages differ from the recording, %d have no recorded counterpart (first: %s)"
          % (mismatched, unmatched, first_bad))
    check(len(received) > 0, "the client received nothing")
    for t in loop:
        n_rec = sum(len(v) for v in recorded.get(t, {}).values())
        rcv, sent, dropped = table.get(t, (None, None, None))
        check(rcv is not None, "%s: not in the bridge's table" % t)
        if rcv is None:
            continue
        if exact:
            check(rcv == n_rec, "%s: the bridge took %d samples from DDS, the recorder %d" % (t, rcv, n_rec))
            check(sent + dropped <= rcv, "%s: sent %d + dropped %d > received %d" % (t, sent, dropped, rcv))
        else:
            check(rcv <= n_rec, "%s: the bridge took %d samples from DDS, more than the recorder's %d"
                  % (t, rcv, n_rec))
            check(sent + dropped == rcv, "%s: sent %d + dropped %d != received %d" % (t, sent, dropped, rcv))
        check(per_topic.get(t, 0) == sent, "%s: the client got %d messages, the bridge sent %d"
              % (t, per_topic.get(t, 0), sent))
        check(per_topic.get(t, 0) * 10 >= n_rec, "%s: the client got %d of %d messages (less than a tenth)"
              % (t, per_topic.get(t, 0), n_rec))
    return (sum(per_topic.get(t, 0) for t in loop), sum(len(v) for t in loop for v in recorded.get(t, {}).values()))


def check_switch_in_recording(check, node, topic_mjs, rec, answer, old, new):
    """A switch answer (`switched ... first command of cycle N ...`) took effect: in the recording
    `rec` (read with tools/mcap-check/topic.mjs, not through the bridge) every torque command
    before cycle N comes from `old` and every one from N on from `new`. Returns N (or None)."""
    m = re.search(r"first command of cycle (\d+)", answer)
    check(m is not None, "no effective cycle in the answer %r" % answer)
    if m is None:
        return None
    effective = int(m.group(1))
    r = subprocess.run([node, topic_mjs, rec, "torque"], capture_output=True, text=True, timeout=300)
    check(r.returncode == 0, "mcap-check topic.mjs: %s" % r.stderr[-500:])
    source = {}
    for line in r.stdout.splitlines():
        j = json.loads(line)
        source[int(j["message"]["stamp"]["cycle"])] = j["message"]["source"]
    before = {v for c, v in source.items() if c < effective}
    after = {v for c, v in source.items() if c >= effective}
    check(before == {old} and after == {new}, "recorded torque sources: before cycle %d %s, from it %s"
          % (effective, before, after))
    return effective


def end_client(check, client, timeout=60):
    """Waits for a Node client that ends when the bridge closes its connection; its stderr."""
    if client is None:
        return ""
    try:
        return client.communicate(timeout=timeout)[1]
    except subprocess.TimeoutExpired:
        client.kill()
        check(False, "the Node client did not end when the bridge closed the connection")
        return client.communicate()[1]
