#!/usr/bin/env python3
"""Draw the paper's Figures 5 and 6, the sideways wrist crossing and the torque-at-exit plots from
`singularis sim` CSVs.

Oetomo & Ang, "Singularity handling on PUMA in operational space formulation" (../shared/paper):
  Figure 5  wrist crossing (section 4.1): position and orientation error, without null motion
            (controller `reduced`) and with it (`reduced-null`; `paper` and `blend` overlaid).
  Figure 6  elbow exit (section 4.2): the error along the elbow's singular direction, without
            re-planning (`reduced-null`) and with it (`paper`, plus `blend`), the elbow factor
            with its threshold band and every boundary crossing.
  sideways  wrist-crossing-sideways (20 mm sideways through the wrist singularity, so joint 4 must
            turn inside the wrist region): joint 4's angle q4, the position error norm and the
            per-cycle ||dtau||_inf of `reduced`, `paper` and `blend`, +-0.4 s around the wrist region.
  torque    tau1..tau6 and the per-cycle ||dtau||_inf within +-0.15 s of every region exit
            (an in_* column going 1 -> 0), one PNG per scenario comparing its controllers.

Usage:
  python3 tools/plot_figures.py --csv-dir DIR --out DIR
      DIR holds <scenario>-<controller>.csv files, e.g. wrist-crossing-reduced.csv
  python3 tools/plot_figures.py --sim build/bin/singularis --out docs/figures
      runs the needed `singularis sim --scenario S --controller C --csv F` itself (temporary
      directory, or --keep-csv DIR), then draws.
  python3 tools/plot_figures.py --recording RUN.mcap [--recording ...] --bin build/bin/singularis --out DIR
      from recordings of deployments (singularis deploy --record): `singularis analyze RUN.mcap
      --csv F` gives each run's CSV (same columns as sim's), named by the scenario and controller the
      recording says it ran; then draws what those runs allow (one run: its torque-at-exit plot).

Writes figure5-wrist-crossing.png, figure6-elbow-exit.png, wrist-sideways-joint4.png and
torque-at-exit-<scenario>.png (--only picks a subset of figure5,figure6,sideways,torque). With --csv-dir
and no --only, wrist-sideways-joint4.png is drawn only when its three CSVs are there (a note otherwise).
Exit status: 0 done, 1 a simulation run or a CSV failed, 2 usage error or a needed CSV missing (then
nothing is drawn). Only the standard library, numpy and matplotlib (Debian's python3-numpy and
python3-matplotlib) are used; the Agg backend draws without a display.

Reading a run is load_run(path) -> {column: numpy array}; another source (a recording) can provide
the same dict and reuse everything else.
"""

import argparse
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
    from matplotlib.patches import Patch
except ImportError as _import_error:  # e.g. a pyenv python3 ahead of Debian's on PATH
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from debian_python import reexec_or_raise

    reexec_or_raise(__name__, "plot_figures.py", _import_error)

# --------------------------------------------------------------------------------------------
# What is drawn from which runs

WRIST_SCENARIO = "wrist-crossing"
ELBOW_SCENARIO = "elbow-retraction"
FIGURE5_CONTROLLERS = ["reduced", "reduced-null", "paper", "blend"]
FIGURE6_CONTROLLERS = ["reduced-null", "paper", "blend"]
FIGURE5_FILE = "figure5-wrist-crossing.png"
FIGURE6_FILE = "figure6-elbow-exit.png"
SIDEWAYS_SCENARIO = "wrist-crossing-sideways"
SIDEWAYS_CONTROLLERS = ["reduced", "paper", "blend"]
SIDEWAYS_FILE = "wrist-sideways-joint4.png"
SIDEWAYS_MARGIN = 0.4  # s shown before and after the wrist region
FIGURES = ["figure5", "figure6", "sideways", "torque"]  # the names --only takes
TORQUE_FILE = "torque-at-exit-%s.png"

# The controllers `singularis sim` knows (components/control/src/controller.cpp), in drawing order.
KNOWN_CONTROLLERS = ["osc", "dls", "reduced", "reduced-null", "paper", "blend"]
CONTROLLER_STYLE = {
    "osc": dict(color="0.45", label="osc (full J, no handling)"),
    "dls": dict(color="tab:brown", label="dls (damped least squares)"),
    "reduced": dict(color="tab:red", label="reduced (no null motion)"),
    "reduced-null": dict(color="tab:blue", label="reduced-null (null motion, no re-planning)"),
    "paper": dict(color="tab:green", label="paper (null motion + re-planning + exit damping)"),
    "blend": dict(color="tab:purple", label="blend (ours)"),
}
COMPONENT_COLORS = ["tab:red", "tab:green", "tab:blue"]  # x, y, z
DEFAULT_ELBOW_THRESHOLD = 0.04  # m, the elbow factor's s0 in the scenarios (|s_elbow| <= s0 inside)
DEFAULT_WINDOW = 0.15  # s either side of an exit in the torque plots
DPI = 150
FIGSIZE = (10.0, 7.0)
REQUIRED_COLUMNS = ["t"]


class PlotError(Exception):
    """A problem with an input, reported as one line and exit status 1 (2 for a missing CSV)."""

    def __init__(self, message, status=1):
        Exception.__init__(self, message)
        self.status = status


# --------------------------------------------------------------------------------------------
# Reading a run (the one place that knows the CSV format)


def load_run(path):
    """Read one `singularis sim --csv` file into {column name: 1-D float numpy array}.

    Any other source of runs (e.g. a DDS recording) only has to return the same dict: t, q1..,
    tau1.., x y z, xd yd zd, ex ey ez, eox eoy eoz, s_<region>, in_<region>, ...
    """
    try:
        with open(path, "r") as f:
            header = f.readline().strip()
            if not header:
                raise PlotError("%s: empty file (no header row)" % path)
            names = [h.strip() for h in header.split(",")]
            data = np.loadtxt(f, delimiter=",", ndmin=2)
    except OSError as e:
        raise PlotError("%s: cannot read: %s" % (path, e.strerror))
    except ValueError as e:
        raise PlotError("%s: not a numeric CSV after the header: %s" % (path, e))
    if data.size == 0:
        raise PlotError("%s: no data rows" % path)
    if data.shape[1] != len(names):
        raise PlotError("%s: %d columns in the header, %d in the rows" % (path, len(names), data.shape[1]))
    run = {name: data[:, i].copy() for i, name in enumerate(names)}
    require_columns(run, REQUIRED_COLUMNS, path)
    return run


def require_columns(run, columns, where):
    missing = [c for c in columns if c not in run]
    if missing:
        raise PlotError("%s: missing column(s) %s" % (where, ", ".join(missing)))


# --------------------------------------------------------------------------------------------
# Quantities computed from a run (tested by tests/tools/test_plot_figures.py)


def region_names(run):
    """Regions recorded in the run, from its in_<name> columns, in column order."""
    return [c[3:] for c in run if c.startswith("in_")]


def find_exits(run):
    """Every region exit: a cycle i whose in_<region> is 0 while cycle i-1 had 1.

    Returns a list of (index, time, region), sorted by index (then region name).
    """
    t = run["t"]
    exits = []
    for region in region_names(run):
        inside = run["in_" + region] > 0.5
        for i in np.nonzero(inside[:-1] & ~inside[1:])[0] + 1:
            exits.append((int(i), float(t[i]), region))
    exits.sort(key=lambda e: (e[0], e[2]))
    return exits


def boundary_crossings(run, region):
    """Every change of in_<region>: list of (index, time, +1 entering | -1 leaving)."""
    t = run["t"]
    inside = run["in_" + region] > 0.5
    changes = np.nonzero(inside[1:] != inside[:-1])[0] + 1
    return [(int(i), float(t[i]), 1 if inside[i] else -1) for i in changes]


def region_intervals(run, region):
    """Time spans spent inside a region, [(t_enter, t_leave)], for shading.

    A span starts at the first cycle inside and ends at the first cycle outside (or the last cycle).
    """
    t = run["t"]
    inside = run["in_" + region] > 0.5
    spans, start = [], None
    for i, flag in enumerate(inside):
        if flag and start is None:
            start = t[i]
        elif not flag and start is not None:
            spans.append((float(start), float(t[i])))
            start = None
    if start is not None:
        spans.append((float(start), float(t[-1])))
    return spans


def singular_direction_error(run):
    """Position error along the elbow's singular direction, in mm, per cycle.

    The direction is the unit vector from the shoulder (base origin) to the controlled point,
    u = (x, y, z)/|(x, y, z)| (outward); the error is (x_d - x) . u. Positive: the arm is nearer
    the shoulder than desired.
    """
    require_columns(run, ["x", "y", "z", "xd", "yd", "zd"], "singular_direction_error")
    p = np.column_stack([run["x"], run["y"], run["z"]])
    pd = np.column_stack([run["xd"], run["yd"], run["zd"]])
    norm = np.linalg.norm(p, axis=1)
    if np.any(norm <= 0.0):
        raise PlotError("singular_direction_error: controlled point at the base origin")
    u = p / norm[:, None]
    return 1e3 * np.sum((pd - p) * u, axis=1)


def torque_columns(run):
    cols, i = [], 1
    while "tau%d" % i in run:
        cols.append("tau%d" % i)
        i += 1
    return cols


def torque_jump(run):
    """Per-cycle ||tau_k - tau_{k-1}||_inf in N m; NaN at the first cycle."""
    cols = torque_columns(run)
    if not cols:
        raise PlotError("torque_jump: no tau1.. columns")
    tau = np.column_stack([run[c] for c in cols])
    jump = np.full(tau.shape[0], np.nan)
    if tau.shape[0] > 1:
        jump[1:] = np.max(np.abs(np.diff(tau, axis=0)), axis=1)
    return jump


def exit_windows(exit_times, half_width):
    """Merge [t - w, t + w] around each exit time into disjoint sorted windows [(lo, hi)]."""
    windows = []
    for t in sorted(exit_times):
        lo, hi = t - half_width, t + half_width
        if windows and lo <= windows[-1][1]:
            windows[-1] = (windows[-1][0], max(windows[-1][1], hi))
        else:
            windows.append((lo, hi))
    return windows


# --------------------------------------------------------------------------------------------
# File names and inputs


def split_run_name(filename):
    """'wrist-crossing-reduced-null.csv' -> ('wrist-crossing', 'reduced-null'), or None."""
    if not filename.endswith(".csv"):
        return None
    stem = filename[: -len(".csv")]
    for controller in sorted(KNOWN_CONTROLLERS, key=len, reverse=True):
        suffix = "-" + controller
        if stem.endswith(suffix) and len(stem) > len(suffix):
            return stem[: -len(suffix)], controller
    return None


def run_path(csv_dir, scenario, controller):
    return os.path.join(csv_dir, "%s-%s.csv" % (scenario, controller))


def needed_runs(figures):
    runs = []
    if "figure5" in figures:
        runs += [(WRIST_SCENARIO, c) for c in FIGURE5_CONTROLLERS]
    if "figure6" in figures:
        runs += [(ELBOW_SCENARIO, c) for c in FIGURE6_CONTROLLERS]
    if "sideways" in figures:
        runs += [(SIDEWAYS_SCENARIO, c) for c in SIDEWAYS_CONTROLLERS]
    if "torque" in figures and not runs:  # torque alone from --sim: the two figure scenarios
        runs = [(WRIST_SCENARIO, c) for c in FIGURE5_CONTROLLERS] + [
            (ELBOW_SCENARIO, c) for c in FIGURE6_CONTROLLERS
        ]
    seen, unique = set(), []
    for r in runs:
        if r not in seen:
            seen.add(r)
            unique.append(r)
    return unique


def controller_order(controllers):
    known = [c for c in KNOWN_CONTROLLERS if c in controllers]
    return known + sorted(c for c in controllers if c not in KNOWN_CONTROLLERS)


def style(controller):
    return CONTROLLER_STYLE.get(controller, dict(color="black", label=controller))


# --------------------------------------------------------------------------------------------
# Drawing helpers


def check_output(path):
    """An output is written only to a regular file (as the singularis verbs do,
    components/framework/include/singularis/framework/atomic_file.hpp): a device node, a FIFO, a
    directory or a symlink to one is refused, unchanged."""
    if os.path.lexists(path) and not os.path.isfile(path):
        kind = ("a directory" if os.path.isdir(path) else
                "a device, a FIFO or a socket" if os.path.exists(path) else None)
        if kind is not None:
            raise PlotError("%s: is %s%s (an output is written only to a regular file)"
                            % (path, "a symlink to " if os.path.islink(path) else "", kind), 2)


def save(fig, path):
    """Write the PNG atomically (a temporary file renamed), so no partial figure is left."""
    check_output(path)
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".png", dir=directory)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=DPI, format="png")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it 0600; give it a normal file's mode
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)


def shade_region(ax, run, region, color="0.85", label=None):
    for k, (lo, hi) in enumerate(region_intervals(run, region)):
        ax.axvspan(lo, hi, color=color, alpha=0.6, lw=0, zorder=0, label=label if k == 0 else None)


def region_span_text(run, region):
    spans = region_intervals(run, region)
    return ", ".join("%.3f-%.3f s" % s for s in spans) if spans else "never inside"


def max_inside(values, run, region):
    inside = run["in_" + region] > 0.5
    return float(np.max(np.abs(values[inside]))) if np.any(inside) else float("nan")


def max_after_exits(jump, run, cycles=10):
    """Largest ||dtau||_inf over the `cycles` cycles from each exit on (as the metric does)."""
    best = float("nan")
    for i, _, _ in find_exits(run):
        seg = jump[i : i + cycles]
        seg = seg[np.isfinite(seg)]
        if seg.size:
            best = np.nanmax([best, float(np.max(seg))])
    return best


# --------------------------------------------------------------------------------------------
# Figure 5: wrist crossing, with and without null motion


def position_error(run, measured=False):
    """Position error x_d - x in mm, per component [(3 arrays)].

    By default from the true position (x, y, z) and the active desired one (xd, yd, zd), as the
    metrics use it; measured=True takes the controller's ex, ey, ez instead, which carry the
    encoder quantization (about +-0.01 mm of noise on the PUMA at 4000 counts).
    """
    if measured:
        return [1e3 * run[k] for k in ("ex", "ey", "ez")]
    return [1e3 * (run[k + "d"] - run[k]) for k in ("x", "y", "z")]


def moving_average(v, n):
    """Centred moving average over n samples (n odd), edges averaged over what exists."""
    if n <= 1:
        return v
    kernel = np.ones(n)
    num = np.convolve(v, kernel, mode="same")
    den = np.convolve(np.ones_like(v), kernel, mode="same")
    return num / den


def figure5(runs, out_path, measured=False, smooth=21, margin=(0.6, 0.8)):
    """runs: {controller: run} for FIGURE5_CONTROLLERS of the wrist-crossing scenario.

    Top: position error x_d - x (true position, see position_error). Bottom: the controller's
    orientation error in degrees, a `smooth`-cycle centred moving average (the raw signal, which
    carries the encoder quantization, faint behind it for the main run of each column). The time
    axis is the wrist region of the main runs with `margin` seconds before and after.
    """
    cols = ["eox", "eoy", "eoz", "in_wrist", "tau1"] + (["ex", "ey", "ez"] if measured else ["x", "y", "z", "xd", "yd", "zd"])
    for c, run in runs.items():
        require_columns(run, cols, "%s-%s" % (WRIST_SCENARIO, c))
    columns = [("reduced", [], "without null motion: reduced"),
               ("reduced-null", ["paper", "blend"], "with null motion: reduced-null\n(paper dashed, blend dotted, overlaid)")]
    pos = {c: position_error(runs[c], measured) for c in runs}
    ori_raw = {c: [np.degrees(runs[c][k]) for k in ("eox", "eoy", "eoz")] for c in runs}
    ori = {c: [moving_average(v, smooth) for v in ori_raw[c]] for c in runs}
    overlay_ls = {"paper": "--", "blend": ":"}

    spans = [s for main, _, _ in columns for s in region_intervals(runs[main], "wrist")]
    t_all = runs[columns[0][0]]["t"]
    if spans:
        xlim = (max(float(t_all[0]), min(s[0] for s in spans) - margin[0]),
                min(float(t_all[-1]), max(s[1] for s in spans) + margin[1]))
    else:
        xlim = (float(t_all[0]), float(t_all[-1]))

    fig, axes = plt.subplots(2, 2, figsize=FIGSIZE, sharex=True, sharey="row")
    for col, (main, overlays, title) in enumerate(columns):
        run = runs[main]
        t = run["t"]
        for row in range(2):
            ax = axes[row, col]
            shade_region(ax, run, "wrist")
            if row == 0:
                series = pos
            else:
                series = ori
                for k in range(3):
                    ax.plot(t, ori_raw[main][k], color=COMPONENT_COLORS[k], lw=0.5, alpha=0.18)
            for k in range(3):
                ax.plot(t, series[main][k], color=COMPONENT_COLORS[k], lw=1.5)
            for ov in overlays:
                for k in range(3):
                    ax.plot(runs[ov]["t"], series[ov][k], color=COMPONENT_COLORS[k], lw=1.0,
                            ls=overlay_ls.get(ov, "-."), alpha=0.8)
                if region_intervals(runs[ov], "wrist") != region_intervals(run, "wrist"):
                    for lo, hi in region_intervals(runs[ov], "wrist"):
                        for edge in (lo, hi):
                            ax.axvline(edge, color="0.3", lw=0.8, ls=overlay_ls.get(ov, "-."))
            ax.axhline(0.0, color="0.3", lw=0.6)
            ax.grid(True, alpha=0.3)
            lines = []
            for c in [main] + overlays:
                peak = [max_inside(series[c][k], runs[c], "wrist") for k in range(3)]
                if row == 0:
                    lines.append("%s: max|e| inside x %.3f y %.3f z %.3f mm; exit jump %.3f N m"
                                 % (c, peak[0], peak[1], peak[2], max_after_exits(torque_jump(runs[c]), runs[c])))
                else:
                    lines.append("%s: max|e_o| inside x %.4f y %.4f z %.4f deg" % ((c,) + tuple(peak)))
            ax.text(0.01, 0.98, "\n".join(lines), transform=ax.transAxes, va="top", ha="left", fontsize=6.8,
                    bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.9))
            if row == 0:
                ax.set_title(title, fontsize=10)
            else:
                ax.set_xlabel("time [s]")
        # say where the region is
        axes[1, col].text(0.99, 0.02, "wrist region: " + region_span_text(run, "wrist"), transform=axes[1, col].transAxes,
                          ha="right", va="bottom", fontsize=7, color="0.3")
    axes[0, 0].set_ylabel("position error $x_d - x$ [mm]\n(base frame%s)" % (", measured" if measured else ""))
    axes[1, 0].set_ylabel("orientation error [deg]\n(rotation vector, base frame)")
    axes[0, 0].set_xlim(*xlim)
    # room for the text boxes above the curves
    for row in range(2):
        lo, hi = axes[row, 0].get_ylim()
        axes[row, 0].set_ylim(lo, hi + 0.35 * (hi - lo))

    handles = [Line2D([], [], color=COMPONENT_COLORS[k], lw=1.5, label="%s component" % "xyz"[k]) for k in range(3)]
    handles += [Line2D([], [], color="0.3", lw=1.5, label="main run of the panel"),
                Line2D([], [], color="0.3", lw=1.0, ls="--", label="paper"),
                Line2D([], [], color="0.3", lw=1.0, ls=":", label="blend"),
                Patch(color="0.85", alpha=0.6, label="inside the wrist region (in_wrist = 1)")]
    fig.legend(handles=handles, loc="lower center", ncol=7, fontsize=7.5, framealpha=0.9, bbox_to_anchor=(0.5, 0.0))
    whole = "whole run %.1f-%.1f s; " % (float(t_all[0]), float(t_all[-1]))
    fig.suptitle("Figure 5 - wrist crossing (%s): tracking error with and without null motion\n"
                 "position: %s; orientation: the controller's error, %d-cycle moving average (raw faint); "
                 "%sshown %.2f-%.2f s"
                 % (WRIST_SCENARIO, "the controller's (measured)" if measured else "true position vs desired",
                    smooth, whole, xlim[0], xlim[1]), fontsize=9.5)
    fig.subplots_adjust(left=0.1, right=0.98, top=0.88, bottom=0.12, hspace=0.08, wspace=0.06)
    save(fig, out_path)


# --------------------------------------------------------------------------------------------
# Figure 6: elbow exit, with and without re-planning


def figure6(runs, out_path, threshold=DEFAULT_ELBOW_THRESHOLD):
    """runs: {controller: run} for FIGURE6_CONTROLLERS of the elbow-retraction scenario."""
    for c, run in runs.items():
        require_columns(run, ["x", "y", "z", "xd", "yd", "zd", "s_elbow", "in_elbow"], "%s-%s" % (ELBOW_SCENARIO, c))
    order = controller_order(list(runs))
    err = {c: singular_direction_error(runs[c]) for c in order}
    cross = {c: boundary_crossings(runs[c], "elbow") for c in order}
    t_end = max(float(runs[c]["t"][-1]) for c in order)
    last = max([x[1] for c in order for x in cross[c]] + [0.0])
    first = min([x[1] for c in order for x in cross[c]] + [0.0])
    zoom = (max(0.0, first - 0.2), min(t_end, last + 0.35))

    fig = plt.figure(figsize=FIGSIZE)
    gs = fig.add_gridspec(3, 2, height_ratios=[3, 3, 1.1], width_ratios=[1, 2.3], hspace=0.12, wspace=0.16)
    ax_e = [fig.add_subplot(gs[0, j]) for j in range(2)]
    ax_s = [fig.add_subplot(gs[1, j], sharex=ax_e[j]) for j in range(2)]
    ax_r = [fig.add_subplot(gs[2, j], sharex=ax_e[j]) for j in range(2)]

    for j in range(2):
        for c in order:
            run, st = runs[c], style(c)
            t = run["t"]
            n_cross = len(cross[c])
            lbl = "%s: %d boundary crossing%s" % (c, n_cross, "" if n_cross == 1 else "s")
            ax_e[j].plot(t, err[c], color=st["color"], lw=1.4 if c != "blend" else 1.1,
                         ls="-" if c != "blend" else "--", label=lbl)
            ax_s[j].plot(t, run["s_elbow"], color=st["color"], lw=1.4 if c != "blend" else 1.1,
                         ls="-" if c != "blend" else "--", label=c)
            for i, tc, d in cross[c]:
                marker = "v" if d < 0 else "^"
                ax_s[j].plot(tc, run["s_elbow"][i], marker=marker, color=st["color"], ms=7, mec="black", mew=0.6,
                             ls="none", zorder=5)
                ax_e[j].plot(tc, err[c][i], marker=marker, color=st["color"], ms=6, mec="black", mew=0.6,
                             ls="none", zorder=5)
        ax_s[j].axhspan(-threshold, threshold, color="0.85", alpha=0.7, lw=0, zorder=0)
        for s in (-threshold, threshold):
            ax_s[j].axhline(s, color="0.4", lw=0.8, ls="--")
        ax_e[j].axhline(0.0, color="0.3", lw=0.6)
        # region raster: one lane per controller, filled while inside
        for lane, c in enumerate(order):
            for lo, hi in region_intervals(runs[c], "elbow"):
                ax_r[j].broken_barh([(lo, hi - lo)], (lane + 0.15, 0.7), color=style(c)["color"], alpha=0.8)
        ax_r[j].set_ylim(0, len(order))
        ax_r[j].set_yticks([k + 0.5 for k in range(len(order))])
        ax_r[j].set_yticklabels(order if j == 0 else [], fontsize=7.5)
        ax_r[j].set_xlabel("time [s]")
        for ax in (ax_e[j], ax_s[j], ax_r[j]):
            ax.grid(True, alpha=0.3)
        plt.setp(ax_e[j].get_xticklabels(), visible=False)
        plt.setp(ax_s[j].get_xticklabels(), visible=False)

    ax_e[0].set_xlim(0.0, t_end)
    ax_e[1].set_xlim(*zoom)
    # y range of the zoomed factor panel: the data inside the zoom window
    sel = [(runs[c]["t"] >= zoom[0]) & (runs[c]["t"] <= zoom[1]) for c in order]
    s_vals = np.concatenate([runs[c]["s_elbow"][m] for c, m in zip(order, sel)] + [np.array([-threshold, threshold])])
    pad = 0.08 * (s_vals.max() - s_vals.min())
    ax_s[1].set_ylim(s_vals.min() - pad, s_vals.max() + pad)

    ax_e[0].set_title("whole run", fontsize=9.5)
    ax_e[1].set_title("zoom on the exits (%.2f-%.2f s); v leave, ^ enter the elbow region" % zoom, fontsize=9.5)
    ax_e[0].set_ylabel("error along the singular\ndirection $e_s$ [mm]")
    ax_s[0].set_ylabel("elbow factor $s_{elbow}$ [m]")
    ax_r[0].set_ylabel("inside", fontsize=8)
    ax_e[1].legend(loc="upper right", fontsize=8, framealpha=0.9)
    handles = [Patch(color="0.85", alpha=0.7, label="elbow region |s| <= %.3g m" % threshold)]
    handles += [Line2D([], [], marker="v", color="0.5", mec="black", ls="none", label="leaves region"),
                Line2D([], [], marker="^", color="0.5", mec="black", ls="none", label="enters region")]
    ax_s[1].legend(handles=handles, loc="lower left", fontsize=8, framealpha=0.9)
    ax_e[0].text(0.97, 0.95, "$\\hat u = (x, y, z)/|(x, y, z)|$:\nshoulder (base origin) to the\ncontrolled point, outward.\n"
                 "$e_s > 0$: the arm is nearer\nthe shoulder than desired\n(ahead, when retracting)",
                 transform=ax_e[0].transAxes, ha="right", va="top", fontsize=7.5,
                 bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.9))
    fig.suptitle("Figure 6 - elbow exit (%s): error along the singular direction $e_s = (x_d - x)\\cdot\\hat u$,\n"
                 "without re-planning (reduced-null) and with it (paper; blend, ours)" % ELBOW_SCENARIO, fontsize=10.5)
    fig.subplots_adjust(left=0.1, right=0.98, top=0.89, bottom=0.08)
    check_threshold(runs, threshold)
    save(fig, out_path)


def check_threshold(runs, threshold):
    """Warn when the factor at the recorded crossings does not sit at +-threshold."""
    at = [abs(runs[c]["s_elbow"][i]) for c in runs for i, _, _ in boundary_crossings(runs[c], "elbow")]
    if at and abs(np.median(at) - threshold) > 0.1 * threshold:
        sys.stderr.write("plot_figures: warning: the elbow crossings happen at |s_elbow| ~ %.4g m, not at the "
                         "threshold %.4g m drawn (use --elbow-threshold)\n" % (float(np.median(at)), threshold))


# --------------------------------------------------------------------------------------------
# Sideways wrist crossing: joint 4 turning inside the wrist region


def position_error_norm(run):
    """|x_d - x| in mm per cycle (true position against the active desired one)."""
    require_columns(run, ["x", "y", "z", "xd", "yd", "zd"], "position_error_norm")
    return 1e3 * np.sqrt(sum((run[k + "d"] - run[k]) ** 2 for k in ("x", "y", "z")))


def figure_sideways(runs, out_path, margin=SIDEWAYS_MARGIN):
    """runs: {controller: run} for SIDEWAYS_CONTROLLERS of the wrist-crossing-sideways scenario.

    Top: q4 (true joint 4 angle). Middle: |x_d - x|. Bottom: per-cycle ||dtau||_inf (log). Light grey:
    some run inside the wrist region; a strip per controller at the top of each panel: that run's
    in_wrist = 1. Time axis: the wrist region of all runs with `margin` seconds either side.
    """
    for c, run in runs.items():
        require_columns(run, ["q4", "x", "y", "z", "xd", "yd", "zd", "in_wrist"], "%s-%s" % (SIDEWAYS_SCENARIO, c))
    order = controller_order(list(runs))
    err = {c: position_error_norm(runs[c]) for c in order}
    jumps = {c: torque_jump(runs[c]) for c in order}
    spans = {c: region_intervals(runs[c], "wrist") for c in order}
    all_spans = [s for c in order for s in spans[c]]
    t_lo = min(float(runs[c]["t"][0]) for c in order)
    t_hi = max(float(runs[c]["t"][-1]) for c in order)
    if all_spans:
        xlim = (max(t_lo, min(s[0] for s in all_spans) - margin), min(t_hi, max(s[1] for s in all_spans) + margin))
    else:
        xlim = (t_lo, t_hi)
    ls = {c: "--" if c == "blend" else "-" for c in order}

    fig, axes = plt.subplots(3, 1, figsize=FIGSIZE, sharex=True, gridspec_kw=dict(height_ratios=[1.1, 1.1, 1.0]))
    strip = 0.035  # height of one controller's strip, in axes fraction
    for ax in axes:
        for c in order:  # grey: some run inside (overlapping spans just darken a little)
            for lo, hi in spans[c]:
                ax.axvspan(lo, hi, color="0.9", alpha=0.55, lw=0, zorder=0)
        for k, c in enumerate(order):
            for lo, hi in spans[c]:
                ax.axvspan(lo, hi, ymin=1 - strip * (k + 1), ymax=1 - strip * k, color=style(c)["color"],
                           alpha=0.85, lw=0, zorder=1)
        ax.grid(True, alpha=0.3)

    handles = []
    for c in order:
        run, st = runs[c], style(c)
        t = run["t"]
        m = (t >= xlim[0]) & (t <= xlim[1])
        axes[0].plot(t, run["q4"], color=st["color"], lw=1.4, ls=ls[c])
        axes[1].plot(t, err[c], color=st["color"], lw=1.4, ls=ls[c])
        axes[2].semilogy(t, np.maximum(jumps[c], 1e-5), color=st["color"], lw=1.0, ls=ls[c])
        if spans[c]:
            q4_in = "q4 %.3f -> %.3f rad" % (np.interp(spans[c][0][0], t, run["q4"]),
                                              np.interp(spans[c][-1][1], t, run["q4"]))
        else:
            q4_in = "never inside the wrist region"
        peak_j = float(np.nanmax(jumps[c][m])) if np.any(m & np.isfinite(jumps[c])) else float("nan")
        lbl = "%s: wrist %s; %s; max |e| %.2f mm; max ||dtau|| %.3g N m shown, %.3g in 10 cycles after exit" % (
            c, region_span_text(run, "wrist"), q4_in, float(np.max(err[c][m])) if np.any(m) else float("nan"),
            peak_j, max_after_exits(jumps[c], run))
        handles.append(Line2D([], [], color=st["color"], lw=1.4, ls=ls[c], label=lbl))
    axes[0].set_xlim(*xlim)
    # y ranges from what is shown, with headroom for the strips
    for ax, values, log in ((axes[0], {c: runs[c]["q4"] for c in order}, False), (axes[1], err, False),
                            (axes[2], {c: np.maximum(jumps[c], 1e-5) for c in order}, True)):
        sel = [v[(runs[c]["t"] >= xlim[0]) & (runs[c]["t"] <= xlim[1])] for c, v in values.items()]
        sel = np.concatenate([v[np.isfinite(v)] for v in sel])
        if sel.size:
            lo, hi = float(np.min(sel)), float(np.max(sel))
            if log:
                ax.set_ylim(lo / 2.0, hi * 10 ** (0.25 * max(np.log10(hi / lo), 1.0)))
            else:
                span = hi - lo if hi > lo else max(abs(hi), 1e-3)
                ax.set_ylim(lo - 0.06 * span, hi + 0.22 * span)
    axes[0].set_ylabel("joint 4 angle $q_4$ [rad]\n(true)")
    axes[1].set_ylabel("position error\n$|x_d - x|$ [mm]")
    axes[2].set_ylabel("per-cycle $||\\Delta\\tau||_\\infty$\n[N m] (log, floor 1e-5)")
    axes[2].set_xlabel("time [s]")
    handles.append(Patch(color="0.9", alpha=0.8, label="inside the wrist region (in_wrist = 1) in some run; "
                                                       "coloured strips at the top: each run's span"))
    fig.legend(handles=handles, loc="lower center", ncol=1, fontsize=7.3, framealpha=0.9, bbox_to_anchor=(0.5, 0.0))
    fig.suptitle("Sideways wrist crossing (%s): joint 4 has to turn inside the wrist region\n"
                 "reduced (no null motion), paper and blend; shown %.2f-%.2f s (wrist region +-%.2g s)"
                 % (SIDEWAYS_SCENARIO, xlim[0], xlim[1], margin), fontsize=10)
    fig.subplots_adjust(left=0.11, right=0.98, top=0.91, bottom=0.08 + 0.027 * len(handles), hspace=0.08)
    save(fig, out_path)


# --------------------------------------------------------------------------------------------
# Torque around each exit


def torque_at_exit(scenario, runs, out_path, half_width=DEFAULT_WINDOW):
    """runs: {controller: run} of one scenario; draws tau and ||dtau||inf around every exit."""
    order = controller_order(list(runs))
    exits = {c: find_exits(runs[c]) for c in order}
    windows = exit_windows([e[1] for c in order for e in exits[c]], half_width)
    max_windows = 4
    note = ""
    if len(windows) > max_windows:
        note = " (first %d of %d exit windows)" % (max_windows, len(windows))
        windows = windows[:max_windows]
    n_tau = max(len(torque_columns(runs[c])) for c in order)
    jumps = {c: torque_jump(runs[c]) for c in order}

    fig = plt.figure(figsize=FIGSIZE)
    title = "Torque around each region exit - %s (+-%.2f s)%s" % (scenario, half_width, note)
    if not windows:
        ax = fig.add_subplot(1, 1, 1)
        ax.axis("off")
        lines = []
        for c in order:
            inside = ["%s region %s" % (r, region_span_text(runs[c], r)) for r in region_names(runs[c])
                      if region_intervals(runs[c], r)]
            lines.append("%s: %s" % (c, ", ".join(inside) + ", never leaves" if inside else "never inside a region"))
        ax.text(0.5, 0.5, "no region exit in any run of %s\n\n%s" % (scenario, "\n".join(lines)),
                ha="center", va="center", fontsize=10)
        fig.suptitle(title, fontsize=11)
        save(fig, out_path)
        return

    n_rows_tau = (n_tau + 1) // 2
    outer = fig.add_gridspec(n_rows_tau + 1, 2, height_ratios=[1] * n_rows_tau + [1.4], hspace=0.35, wspace=0.18)
    nw = len(windows)

    def window_axes(cell, share_y_with=None):
        sub = cell.subgridspec(1, nw, wspace=0.06)
        axs = []
        for w in range(nw):
            ax = fig.add_subplot(sub[0, w], sharey=axs[0] if axs else share_y_with)
            axs.append(ax)
        return axs

    def draw_window_edges(axs):
        for w, ax in enumerate(axs):
            ax.set_xlim(*windows[w])
            if w > 0:
                plt.setp(ax.get_yticklabels(), visible=False)
                ax.spines["left"].set_linestyle((0, (2, 2)))
            if w < nw - 1:
                ax.spines["right"].set_linestyle((0, (2, 2)))
            ax.grid(True, alpha=0.3)
            ax.tick_params(labelsize=7.5)
            for c in order:
                for _, te, _ in exits[c]:
                    if windows[w][0] <= te <= windows[w][1]:
                        ax.axvline(te, color=style(c)["color"], lw=0.9, ls=":", alpha=0.9)

    def in_windows(t):
        m = np.zeros_like(t, dtype=bool)
        for lo, hi in windows:
            m |= (t >= lo) & (t <= hi)
        return m

    for j in range(n_tau):
        col = "tau%d" % (j + 1)
        axs = window_axes(outer[j // 2, j % 2])
        lo_hi = []
        for c in order:
            if col not in runs[c]:
                continue
            t = runs[c]["t"]
            m = in_windows(t)
            for ax in axs:
                ax.plot(t, runs[c][col], color=style(c)["color"], lw=1.1, ls="--" if c == "blend" else "-")
            if np.any(m):
                lo_hi += [np.min(runs[c][col][m]), np.max(runs[c][col][m])]
        if lo_hi:
            lo, hi = min(lo_hi), max(lo_hi)
            pad = 0.08 * (hi - lo) if hi > lo else 0.05 * max(abs(hi), 1e-3)
            axs[0].set_ylim(lo - pad, hi + pad)
        draw_window_edges(axs)
        axs[0].set_ylabel("$\\tau_%d$ [N m]" % (j + 1), fontsize=9)
        if j // 2 < n_rows_tau - 1:
            for ax in axs:
                plt.setp(ax.get_xticklabels(), visible=False)

    axs = window_axes(outer[n_rows_tau, :])
    handles = []
    for c in order:
        t, jump = runs[c]["t"], jumps[c]
        for ax in axs:
            ax.semilogy(t, np.maximum(jump, 1e-5), color=style(c)["color"], lw=1.1, ls="--" if c == "blend" else "-")
        n_exit = len(exits[c])
        peak = max_after_exits(jump, runs[c])
        m = in_windows(t) & np.isfinite(jump)
        peak_w = float(np.max(jump[m])) if np.any(m) else float("nan")
        if n_exit:
            lbl = "%s: %d exit%s, max ||dtau|| %.3g N m in windows, %.3g in 10 cycles after exit" % (
                c, n_exit, "" if n_exit == 1 else "s", peak_w, peak)
        else:
            lbl = "%s: no exit (%s)" % (c, "; ".join("%s %s" % (r, region_span_text(runs[c], r))
                                                      for r in region_names(runs[c])
                                                      if region_intervals(runs[c], r)) or "never inside")
        handles.append(Line2D([], [], color=style(c)["color"], lw=1.3, ls="--" if c == "blend" else "-", label=lbl))
    draw_window_edges(axs)
    axs[0].set_ylabel("per-cycle $||\\Delta\\tau||_\\infty$\n[N m] (log, floor 1e-5)", fontsize=9)
    for ax in axs:
        ax.set_xlabel("time [s]", fontsize=9)
    handles.append(Line2D([], [], color="0.3", lw=0.9, ls=":", label="region exit (in_* 1 -> 0), per controller"))
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.955), ncol=2, fontsize=7.5, framealpha=0.9)
    fig.suptitle(title, fontsize=11)
    legend_rows = (len(handles) + 1) // 2
    fig.subplots_adjust(left=0.08, right=0.98, top=0.915 - 0.024 * legend_rows, bottom=0.07)
    save(fig, out_path)


# --------------------------------------------------------------------------------------------
# Sources: a directory of CSVs, or running the simulator


def run_simulations(binary, runs, directory):
    """Run `binary sim --scenario S --controller C --csv DIR/S-C.csv` for every (S, C)."""
    if not (os.path.isfile(binary) and os.access(binary, os.X_OK)):
        raise PlotError("--sim %s: not an executable file (build it: cmake --build build --target singularis)" % binary, 2)
    for scenario, controller in runs:
        path = run_path(directory, scenario, controller)
        cmd = [binary, "sim", "--scenario", scenario, "--controller", controller, "--csv", path, "--overwrite"]
        sys.stderr.write("plot_figures: %s\n" % " ".join(cmd))
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
        if proc.returncode != 0 or not os.path.exists(path):
            raise PlotError("%s failed (status %d): %s" % (" ".join(cmd), proc.returncode,
                                                           (proc.stderr or proc.stdout).strip()))


def analyze_recordings(binary, recordings, directory):
    """Run `binary analyze REC --csv ... --json ...` for every recording; name each CSV after the
    scenario and controller of its metrics JSON. Returns the figures the runs allow."""
    import json
    if not (os.path.isfile(binary) and os.access(binary, os.X_OK)):
        raise PlotError("--bin %s: not an executable file (build it: cmake --build build --target singularis)" % binary, 2)
    have = set()
    for rec in recordings:
        if not os.path.isfile(rec):
            raise PlotError("--recording %s: no such file" % rec, 2)
        tmp_csv, tmp_json = os.path.join(directory, "run.csv"), os.path.join(directory, "run.json")
        cmd = [binary, "analyze", rec, "--csv", tmp_csv, "--json", tmp_json, "--overwrite"]
        sys.stderr.write("plot_figures: %s\n" % " ".join(cmd))
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
        if proc.returncode != 0:
            raise PlotError("%s failed (status %d): %s" % (" ".join(cmd), proc.returncode, proc.stderr.strip()))
        with open(tmp_json) as f:
            m = json.load(f)
        os.replace(tmp_csv, run_path(directory, m["scenario"], m["controller"]))
        os.remove(tmp_json)
        have.add((m["scenario"], m["controller"]))
    figures = ["torque"]
    if all((WRIST_SCENARIO, c) in have for c in FIGURE5_CONTROLLERS):
        figures.append("figure5")
    if all((ELBOW_SCENARIO, c) in have for c in FIGURE6_CONTROLLERS):
        figures.append("figure6")
    if all((SIDEWAYS_SCENARIO, c) in have for c in SIDEWAYS_CONTROLLERS):
        figures.append("sideways")
    return figures


def draw_all(csv_dir, out_dir, figures, threshold, half_width, measured=False, optional=()):
    """Check every needed CSV first (exit 2 naming the missing ones), then draw. Returns the PNGs.

    A figure named in `optional` whose CSVs are not all there is skipped (with a note) instead.
    """
    missing = []
    figures = list(figures)
    if "sideways" in figures:
        absent = [run_path(csv_dir, SIDEWAYS_SCENARIO, c) for c in SIDEWAYS_CONTROLLERS
                  if not os.path.isfile(run_path(csv_dir, SIDEWAYS_SCENARIO, c))]
        if absent and "sideways" in optional:
            sys.stderr.write("plot_figures: note: %s not drawn, no %s\n" % (SIDEWAYS_FILE, ", ".join(absent)))
            figures.remove("sideways")
        else:
            missing += absent
    if "figure5" in figures:
        missing += [run_path(csv_dir, WRIST_SCENARIO, c) for c in FIGURE5_CONTROLLERS
                    if not os.path.isfile(run_path(csv_dir, WRIST_SCENARIO, c))]
    if "figure6" in figures:
        missing += [run_path(csv_dir, ELBOW_SCENARIO, c) for c in FIGURE6_CONTROLLERS
                    if not os.path.isfile(run_path(csv_dir, ELBOW_SCENARIO, c))]
    by_scenario = {}
    if "torque" in figures:
        for name in sorted(os.listdir(csv_dir)):
            parsed = split_run_name(name)
            if parsed:
                by_scenario.setdefault(parsed[0], []).append(parsed[1])
            elif name.endswith(".csv"):
                sys.stderr.write("plot_figures: note: %s is not <scenario>-<controller>.csv with a known "
                                 "controller (%s); skipped\n" % (os.path.join(csv_dir, name), ", ".join(KNOWN_CONTROLLERS)))
        if not by_scenario:
            missing.append(os.path.join(csv_dir, "<scenario>-<controller>.csv (none found for the torque plots)"))
    if missing:
        raise PlotError("missing CSV file(s), nothing drawn:\n  " + "\n  ".join(missing) +
                        "\n(write them with: singularis sim --scenario NAME --controller NAME --csv FILE, "
                        "or use --sim BUILD_BIN)", 2)

    cache = {}

    def get(scenario, controller):
        key = (scenario, controller)
        if key not in cache:
            cache[key] = load_run(run_path(csv_dir, scenario, controller))
        return cache[key]

    # Load everything before drawing, so a bad CSV leaves no figure behind.
    jobs = []
    if "figure5" in figures:
        r5 = {c: get(WRIST_SCENARIO, c) for c in FIGURE5_CONTROLLERS}
        jobs.append((FIGURE5_FILE, lambda p, r=r5: figure5(r, p, measured)))
    if "figure6" in figures:
        r6 = {c: get(ELBOW_SCENARIO, c) for c in FIGURE6_CONTROLLERS}
        jobs.append((FIGURE6_FILE, lambda p, r=r6: figure6(r, p, threshold)))
    if "sideways" in figures:
        rs = {c: get(SIDEWAYS_SCENARIO, c) for c in SIDEWAYS_CONTROLLERS}
        jobs.append((SIDEWAYS_FILE, lambda p, r=rs: figure_sideways(r, p)))
    for scenario in sorted(by_scenario):
        rt = {c: get(scenario, c) for c in by_scenario[scenario]}
        jobs.append((TORQUE_FILE % scenario, lambda p, s=scenario, r=rt: torque_at_exit(s, r, p, half_width)))

    check_out_dir(out_dir, [])
    os.makedirs(out_dir, exist_ok=True)
    for name, _ in jobs:
        check_output(os.path.join(out_dir, name))
    written = []
    for name, draw in jobs:
        path = os.path.join(out_dir, name)
        draw(path)
        written.append(path)
    return written


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--csv-dir", metavar="DIR", help="directory of <scenario>-<controller>.csv files")
    src.add_argument("--sim", metavar="BUILD_BIN", help="the singularis binary; runs the needed sims itself")
    src.add_argument("--recording", metavar="FILE", action="append",
                     help="a recorded run (MCAP, singularis deploy --record); repeatable")
    p.add_argument("--bin", metavar="BUILD_BIN", help="with --recording: the singularis binary (runs analyze)")
    p.add_argument("--out", metavar="DIR", required=True, help="where the PNGs go (created if missing)")
    p.add_argument("--keep-csv", metavar="DIR", help="with --sim: write the CSVs here instead of a temporary directory")
    p.add_argument("--only", metavar="LIST",
                   help="comma-separated subset of %s (default: all; with --csv-dir, sideways only if its "
                        "CSVs are there)" % ",".join(FIGURES))
    p.add_argument("--elbow-threshold", metavar="M", type=float, default=DEFAULT_ELBOW_THRESHOLD,
                   help="the elbow factor's threshold s0 drawn as the band +-s0 (default %(default)s m)")
    p.add_argument("--measured-error", action="store_true",
                   help="Figure 5 position error from the controller's ex, ey, ez (encoder-quantized) instead of "
                        "the true x_d - x")
    p.add_argument("--window", metavar="S", type=float, default=DEFAULT_WINDOW,
                   help="half-width of the torque window around each exit (default %(default)s s)")
    args = p.parse_args(argv)
    figures = [f.strip() for f in (args.only if args.only is not None else ",".join(FIGURES)).split(",") if f.strip()]
    bad = [f for f in figures if f not in FIGURES]
    if bad or not figures:
        p.error("--only: unknown %s (valid: %s)" % (", ".join(bad or ["(empty)"]), ", ".join(FIGURES)))
    if args.keep_csv and not (args.sim or args.recording):
        p.error("--keep-csv goes with --sim or --recording")
    if args.recording and not args.bin:
        p.error("--recording needs --bin BUILD_BIN (the singularis program, for singularis analyze)")
    if not args.elbow_threshold > 0 or not args.window > 0:
        p.error("--elbow-threshold and --window must be positive")
    args.figures = figures
    return args


def check_out_dir(out_dir, figures):
    """--out and the figures' names in it, before anything runs."""
    if os.path.lexists(out_dir) and not os.path.isdir(out_dir):
        raise PlotError("--out %s: not a directory" % out_dir, 2)
    names = {"figure5": FIGURE5_FILE, "figure6": FIGURE6_FILE, "sideways": SIDEWAYS_FILE}
    for f in figures:
        if f in names:
            check_output(os.path.join(out_dir, names[f]))
    for scenario in (WRIST_SCENARIO, ELBOW_SCENARIO, SIDEWAYS_SCENARIO):
        if "torque" in figures:
            check_output(os.path.join(out_dir, TORQUE_FILE % scenario))


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        check_out_dir(args.out, args.figures)
        if args.recording:
            csv_dir = args.keep_csv or tempfile.mkdtemp(prefix="singularis-figures-")
            os.makedirs(csv_dir, exist_ok=True)
            try:
                possible = analyze_recordings(args.bin, args.recording, csv_dir)
                figures = [f for f in args.figures if f in possible]
                if not figures:
                    raise PlotError("the recordings allow only %s" % ", ".join(possible), 2)
                written = draw_all(csv_dir, args.out, figures, args.elbow_threshold, args.window, args.measured_error)
            finally:
                if not args.keep_csv:
                    shutil.rmtree(csv_dir, ignore_errors=True)
        elif args.sim:
            if args.keep_csv:
                os.makedirs(args.keep_csv, exist_ok=True)
                csv_dir, cleanup = args.keep_csv, None
            else:
                csv_dir = cleanup = tempfile.mkdtemp(prefix="singularis-figures-")
            try:
                run_simulations(args.sim, needed_runs(args.figures), csv_dir)
                written = draw_all(csv_dir, args.out, args.figures, args.elbow_threshold, args.window, args.measured_error)
            finally:
                if cleanup:
                    shutil.rmtree(cleanup, ignore_errors=True)
        else:
            if not os.path.isdir(args.csv_dir):
                raise PlotError("--csv-dir %s: not a directory" % args.csv_dir, 2)
            # Without --only, the sideways figure is drawn when its CSVs are there.
            optional = ("sideways",) if args.only is None else ()
            written = draw_all(args.csv_dir, args.out, args.figures, args.elbow_threshold, args.window,
                               args.measured_error, optional)
    except PlotError as e:
        sys.stderr.write("plot_figures: %s\n" % e)
        return e.status
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
