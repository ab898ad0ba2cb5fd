#!/usr/bin/env python3
"""The table of docs/benchmark.md, "At fixed encoder noise": failure rate and clean paths of the
handling laws and dls per family, one column per benchmark directory (the JSON files of
`singularis sim --family F --json`).

  python3 tools/noise_table.py docs/benchmark docs/benchmark/noise-0.5 docs/benchmark/noise-1

Prints the Markdown table. Only the standard library.
"""
import json
import os
import sys

FAMILIES = ["puma-wrist", "puma-elbow", "puma-shoulder", "ur5e-wrist", "ur5e-elbow", "ur5e-shoulder"]
LAWS = ["paper", "paper-replan", "blend", "dls"]


def label(d):
    base = os.path.basename(os.path.normpath(d))
    return "drawn 0-1" if base == "benchmark" else base


def summaries(d):
    out = {}
    for f in FAMILIES:
        with open(os.path.join(d, f + ".json")) as fh:
            for fam in json.load(fh)["families"]:
                out[fam["family"]] = fam["summary"]
    return out


def pct(x):
    return ("%.1f" % (100.0 * x)).rstrip("0").rstrip(".") + " %"


def main(dirs):
    tabs = [summaries(d) for d in dirs]
    print("| family | law | " + " | ".join("failures, clean (%s)" % label(d) for d in dirs) + " |")
    print("|---|---|" + "---|" * len(dirs))
    for f in FAMILIES:
        for law in LAWS:
            cells = ["%s, %d" % (pct(t[f][law]["failure_rate"]), t[f][law]["clean"]) for t in tabs]
            print("| %s | `%s` | %s |" % (f, law, " | ".join(cells)))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
