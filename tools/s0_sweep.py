#!/usr/bin/env python3
"""Sweep the singular-region thresholds s0 and plot how the paper and blend laws react.

For every scale factor F, runs
  singularis sim --compare --scenarios wrist-crossing,wrist-crossing-sideways,elbow-retraction,shoulder-crossing
                 --controllers paper,blend --s0-scale F --json TMP
(--s0-scale multiplies every region's threshold s0: wrist 0.1, elbow 0.04 m, shoulder 0.04 m), collects
all the metrics into one JSON file, a list of {"s0_scale": F, "scenario": ..., "controller": ..., ...the
metrics of that run...}, and draws one PNG: a column per scenario, rows the exit torque step
(max_torque_jump_at_exit, log axis, the run's noise floor torque_jump_noise_floor dashed in the same
colour), the max position error and the saturated cycles, against F; one line per law (colours as in
tools/plot_figures.py). A null metric (e.g. no region exit) is left out, a gap in its line.

Usage:
  python3 tools/s0_sweep.py --sim build/bin/singularis --json docs/s0-sweep.json \\
      --out-png docs/figures/s0-sweep.png [--scales 0.5,0.75,1,1.5,2]
      [--scenarios A,B,...] [--controllers X,Y,...]

Defaults: --sim build/bin/singularis, --json docs/s0-sweep.json, --out-png docs/figures/s0-sweep.png
(relative to the repository root); explicit paths are relative to the current directory.
Both files are written only when every run succeeded (temporary files renamed), so a failed sweep
leaves no partial output. Exit status: 0 done, 1 a simulation run failed or gave unreadable metrics,
2 usage error (bad option, the binary missing). Only the standard library, numpy and matplotlib
(Debian's python3-numpy and python3-matplotlib) are used; the Agg backend draws without a display.
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FixedLocator, MaxNLocator, NullLocator
except ImportError as _import_error:  # e.g. a pyenv python3 ahead of Debian's on PATH
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from debian_python import reexec_or_raise

    reexec_or_raise(__name__, "s0_sweep.py", _import_error)

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.dont_write_bytecode = True  # importing plot_figures must not leave a __pycache__ in tools/
sys.path.insert(0, HERE)
from plot_figures import CONTROLLER_STYLE  # noqa: E402  (one place for the laws' colours)

DEFAULT_SCALES = [0.5, 0.75, 1.0, 1.5, 2.0]
DEFAULT_SCENARIOS = ["wrist-crossing", "wrist-crossing-sideways", "elbow-retraction", "shoulder-crossing"]
DEFAULT_CONTROLLERS = ["paper", "blend"]
DEFAULT_SIM = os.path.join(REPO, "build", "bin", "singularis")
DEFAULT_JSON = os.path.join(REPO, "docs", "s0-sweep.json")
DEFAULT_PNG = os.path.join(REPO, "docs", "figures", "s0-sweep.png")
NOMINAL_S0 = "wrist 0.1, elbow 0.04 m, shoulder 0.04 m"  # the scenarios' thresholds at F = 1
# Rows of the figure: (metric key, y label, log axis)
ROWS = [
    ("max_torque_jump_at_exit", "exit torque step\nmax $||\\Delta\\tau||_\\infty$ at exit [N m]", True),
    ("max_position_error_mm", "max position error [mm]", False),
    ("saturated_cycles", "saturated cycles", False),
]
NOISE_KEY = "torque_jump_noise_floor"
# Wider line and marker for the first law, so an identical second law still shows the first beneath it.
LINE_WIDTHS = [2.4, 1.3]
MARKER_SIZES = [6.0, 3.5]
DPI = 150


class SweepError(Exception):
    """A problem reported as one line; status 1 (a run failed) or 2 (usage)."""

    def __init__(self, message, status=1):
        Exception.__init__(self, message)
        self.status = status


# --------------------------------------------------------------------------------------------
# Running the sweep


def run_compare(binary, scale, scenarios, controllers, directory):
    """One `sim --compare` at s0 scale `scale`; returns its list of metrics dicts, each with s0_scale."""
    out = os.path.join(directory, "compare-%g.json" % scale)
    cmd = [binary, "sim", "--compare", "--scenarios", ",".join(scenarios), "--controllers", ",".join(controllers),
           "--s0-scale", repr(scale), "--json", out, "--overwrite"]
    sys.stderr.write("s0_sweep: %s\n" % " ".join(cmd))
    try:
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    except OSError as e:
        raise SweepError("cannot run %s: %s" % (binary, e.strerror))
    if proc.returncode != 0:
        msg = (proc.stderr or proc.stdout).strip().splitlines()
        raise SweepError("%s failed (status %d): %s" % (" ".join(cmd), proc.returncode, msg[-1] if msg else "no output"))
    try:
        with open(out) as f:
            runs = json.load(f)
    except (OSError, ValueError) as e:
        raise SweepError("--s0-scale %g: no readable metrics JSON from %s: %s" % (scale, binary, e))
    if not isinstance(runs, list) or not all(isinstance(r, dict) for r in runs):
        raise SweepError("--s0-scale %g: %s: expected a JSON array of metrics objects" % (scale, out))
    have = {(r.get("scenario"), r.get("controller")) for r in runs}
    missing = ["%s/%s" % (s, c) for s in scenarios for c in controllers if (s, c) not in have]
    if missing:
        raise SweepError("--s0-scale %g: no metrics for %s" % (scale, ", ".join(missing)))
    records = []
    for r in runs:
        rec = {"s0_scale": scale}
        rec.update(r)
        records.append(rec)
    return records


def sweep(binary, scales, scenarios, controllers):
    if not (os.path.isfile(binary) and os.access(binary, os.X_OK)):
        raise SweepError("--sim %s: not an executable file (build it: cmake --build build --target singularis)"
                         % binary, 2)
    directory = tempfile.mkdtemp(prefix="singularis-s0-sweep-")
    try:
        records = []
        for scale in scales:
            records += run_compare(binary, scale, scenarios, controllers, directory)
        return records
    finally:
        shutil.rmtree(directory, ignore_errors=True)


# --------------------------------------------------------------------------------------------
# Drawing


def series(records, scenario, controller, key, scales):
    """The metric per scale as floats, NaN where it is null or absent (drawn as a gap)."""
    by_scale = {r["s0_scale"]: r.get(key) for r in records
                if r.get("scenario") == scenario and r.get("controller") == controller}
    out = []
    for s in scales:
        v = by_scale.get(s)
        out.append(float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else float("nan"))
    return np.array(out)


def line_width(k):
    return LINE_WIDTHS[min(k, len(LINE_WIDTHS) - 1)]


def marker_size(k):
    return MARKER_SIZES[min(k, len(MARKER_SIZES) - 1)]


def style(controller):
    return CONTROLLER_STYLE.get(controller, dict(color="black", label=controller))


def draw(records, scales, scenarios, controllers):
    """The figure (not saved): rows ROWS, one column per scenario, x the s0 scale (log2 axis)."""
    nrow, ncol = len(ROWS), len(scenarios)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol + 0.8, 2.5 * nrow + 1.4), sharex=True, squeeze=False)
    x = np.array(scales)
    for j, scenario in enumerate(scenarios):
        for i, (key, ylabel, log) in enumerate(ROWS):
            ax = axes[i, j]
            for k, c in enumerate(controllers):
                st = style(c)
                y = series(records, scenario, c, key, scales)
                if log:
                    y = np.where(y > 0, y, np.nan)  # a log axis cannot show 0
                ax.plot(x, y, color=st["color"], lw=line_width(k), marker="o", ms=marker_size(k), zorder=3 + k)
                if key == "max_torque_jump_at_exit":
                    floor = series(records, scenario, c, NOISE_KEY, scales)
                    ax.plot(x, np.where(floor > 0, floor, np.nan), color=st["color"], lw=1.1, ls="--", alpha=0.8)
                # Say where a law has no value (e.g. never leaves a region), so a gap is not a mystery.
                gaps = [s for s, v in zip(scales, y) if not np.isfinite(v)]
                if gaps:
                    ax.text(0.02, 0.02 + 0.09 * controllers.index(c),
                            "%s: none at F = %s" % (c, ", ".join("%g" % s for s in gaps)),
                            transform=ax.transAxes, fontsize=6.5, color=st["color"], va="bottom")
            if log:
                ax.set_yscale("log")
            else:  # counts and errors from zero, so a tiny spread does not look like a big one
                top = ax.get_ylim()[1]
                if key == "saturated_cycles":
                    top = max(top, 5.0)
                    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
                ax.set_ylim(-0.03 * top, top)
            ax.axvline(1.0, color="0.5", lw=0.8, ls=":")
            ax.grid(True, which="major", alpha=0.3)
            ax.tick_params(labelsize=7.5)
            if j == 0:
                ax.set_ylabel(ylabel, fontsize=8.5)
            if i == 0:
                ax.set_title(scenario, fontsize=10)
            if i == nrow - 1:
                ax.set_xlabel("s0 scale F", fontsize=8.5)
    for ax in axes.flat:
        ax.set_xscale("log", base=2)
        ax.xaxis.set_major_locator(FixedLocator(scales))
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xticklabels(["%g" % s for s in scales])
        pad = 2 ** (0.06 * math.log2(max(scales) / min(scales))) if len(scales) > 1 else 1.2
        ax.set_xlim(min(scales) / pad, max(scales) * pad)

    handles = [Line2D([], [], color=style(c)["color"], lw=line_width(k), marker="o", ms=marker_size(k),
                      label=style(c)["label"]) for k, c in enumerate(controllers)]
    handles.append(Line2D([], [], color="0.3", lw=1.1, ls="--", label="torque-jump noise floor of the run (same colour)"))
    handles.append(Line2D([], [], color="0.5", lw=0.8, ls=":", label="F = 1 (nominal s0)"))
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=8, framealpha=0.9, bbox_to_anchor=(0.5, 0.0))
    fig.suptitle("Sensitivity to the singular-region threshold: every s0 scaled by F (at F = 1: %s)" % NOMINAL_S0,
                 fontsize=10.5)
    legend_rows = (len(handles) + 1) // 2
    fig.subplots_adjust(left=0.08, right=0.985, top=0.92, bottom=0.06 + 0.03 * legend_rows, hspace=0.12, wspace=0.25)
    return fig


# --------------------------------------------------------------------------------------------
# Writing (both files or neither)


def temp_beside(path, suffix):
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=suffix, dir=directory)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it 0600; give it a normal file's mode
    return tmp


def write_outputs(records, fig, json_path, png_path):
    tmps = []
    try:
        try:
            tmp_json = temp_beside(json_path, ".json")
            tmps.append(tmp_json)
            with open(tmp_json, "w") as f:
                json.dump(records, f, indent=2, allow_nan=False)
                f.write("\n")
            tmp_png = temp_beside(png_path, ".png")
            tmps.append(tmp_png)
            fig.savefig(tmp_png, dpi=DPI, format="png")
            os.replace(tmp_json, json_path)
            os.replace(tmp_png, png_path)
        except OSError as e:
            raise SweepError("cannot write %s: %s" % (e.filename or "output", e.strerror))
        except ValueError as e:  # a NaN/inf metric cannot be written as JSON
            raise SweepError("cannot write %s: %s" % (json_path, e))
    finally:
        plt.close(fig)
        for tmp in tmps:
            if os.path.exists(tmp):
                os.unlink(tmp)


# --------------------------------------------------------------------------------------------


def parse_list(text, what, p):
    items = [s.strip() for s in text.split(",") if s.strip()]
    if not items:
        p.error("%s: empty list" % what)
    if len(set(items)) != len(items):
        p.error("%s: duplicate entries in %s" % (what, text))
    return items


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sim", metavar="BUILD_BIN", default=DEFAULT_SIM,
                   help="the singularis binary (default: build/bin/singularis in the repository)")
    p.add_argument("--json", metavar="OUT", default=DEFAULT_JSON,
                   help="the collected metrics (default: docs/s0-sweep.json in the repository)")
    p.add_argument("--out-png", metavar="PNG", default=DEFAULT_PNG,
                   help="the figure (default: docs/figures/s0-sweep.png in the repository)")
    p.add_argument("--scales", metavar="LIST", default=",".join("%g" % s for s in DEFAULT_SCALES),
                   help="comma-separated s0 scale factors > 0 (default %(default)s)")
    p.add_argument("--scenarios", metavar="LIST", default=",".join(DEFAULT_SCENARIOS),
                   help="comma-separated scenarios, one column each (default %(default)s)")
    p.add_argument("--controllers", metavar="LIST", default=",".join(DEFAULT_CONTROLLERS),
                   help="comma-separated control laws, one line each (default %(default)s)")
    args = p.parse_args(argv)
    scales = []
    for s in parse_list(args.scales, "--scales", p):
        try:
            v = float(s)
        except ValueError:
            p.error("--scales: %r is not a number" % s)
        if not (math.isfinite(v) and v > 0):
            p.error("--scales: %r is not a factor > 0" % s)
        scales.append(v)
    if len(set(scales)) != len(scales):
        p.error("--scales: the same factor twice in %s" % args.scales)
    args.scale_list = sorted(scales)
    args.scenario_list = parse_list(args.scenarios, "--scenarios", p)
    args.controller_list = parse_list(args.controllers, "--controllers", p)
    if os.path.abspath(args.json) == os.path.abspath(args.out_png):
        p.error("--json and --out-png name the same file")
    return args


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        records = sweep(args.sim, args.scale_list, args.scenario_list, args.controller_list)
        fig = draw(records, args.scale_list, args.scenario_list, args.controller_list)
        write_outputs(records, fig, args.json, args.out_png)
    except SweepError as e:
        sys.stderr.write("s0_sweep: %s\n" % e)
        return e.status
    except KeyboardInterrupt:
        sys.stderr.write("s0_sweep: interrupted, nothing written\n")
        return 1
    print(args.json)
    print(args.out_png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
