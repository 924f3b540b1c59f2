#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Figures of a task-space run (config/desk_to_arm6.yaml; docs/task_space.md) from a CSV with the
task-space columns (teleop_sim's, merge_node_csv.py's merge of the node CSVs, or teleop_record's
export).

Usage::

    plot_task_space.py CSV --out-dir DIR [--config YAML [--set K=V ...]] [--title TEXT]

Writes into DIR (created if missing) and prints each path on its own line:

task_paths.png
    The tool paths from above (x-y) and from the side (x-z): the slave's mapped target (the
    master's motion, scaled and registered) and the slave's tool, with each clutch-out and
    clutch-in marked and the workspace box drawn (from --config).
task_force.png
    The contact force on the table (z, the device's truth), the slave's tool-force estimate and
    what the master rendered divided by the force scale (from --config; 1 without), with the
    clutched spans shaded.
task_tracking.png
    The tool's distance to its target (mm) and the angle between their orientations (degrees),
    and the follow state (0 disabled, 1 aligning, 2 following, 3 clutched, 4 cannot follow).

Errors (a missing file or column, a bad config) print one line on stderr and exit with 2.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python",
                                "teleop"))
import run_config  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import task_space_metrics  # noqa: E402  (its load: the same columns, the same checks)

PROG = "plot_task_space.py"


def fail(msg):
    print(f"{PROG}: {msg}", file=sys.stderr)
    sys.exit(2)


def spans(t, flags):
    """[(start, end)] of the runs where `flags` holds."""
    out, start = [], None
    for ti, f in zip(t, flags):
        if f and start is None:
            start = ti
        if not f and start is not None:
            out.append((start, ti))
            start = None
    if start is not None:
        out.append((start, t[-1]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--title", default="")
    run_config.add_arguments(ap)
    args = ap.parse_args()
    task_space_metrics.fail = fail  # its messages under this script's name
    params = task_space_metrics.config_parameters(args)
    col = task_space_metrics.load(args.csv)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(args.out_dir, exist_ok=True)
    suffix = f" ({args.title})" if args.title else ""
    t = col["t"]
    state = col["follow_state"]
    clutched = spans(t, [s == 3 for s in state])
    paths = []

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8))
    for ax, (a, b) in zip(axes, (("x", "y"), ("x", "z"))):
        ax.plot(col[f"xs_ee_ref_{a}"], col[f"xs_ee_ref_{b}"], label="target (the master, mapped)",
                alpha=0.7)
        ax.plot(col[f"xs_ee_{a}"], col[f"xs_ee_{b}"], "--", label="slave tool")
        for i in range(1, len(t)):
            if state[i] == 3 and state[i - 1] != 3:
                ax.plot(col[f"xs_ee_{a}"][i], col[f"xs_ee_{b}"][i], "v", color="C3", ms=8,
                        label="clutch-out" if "clutch-out" not in
                        [h.get_label() for h in ax.lines] else None)
            if state[i] != 3 and state[i - 1] == 3:
                ax.plot(col[f"xs_ee_{a}"][i], col[f"xs_ee_{b}"][i], "^", color="C2", ms=8,
                        label="clutch-in" if "clutch-in" not in
                        [h.get_label() for h in ax.lines] else None)
        if params is not None:
            ia, ib = "xyz".index(a), "xyz".index(b)
            lo, hi = params["box_min_m"], params["box_max_m"]
            if max(abs(v) for v in lo + hi) < 100:  # a box, not the loader's default
                ax.plot([lo[ia], hi[ia], hi[ia], lo[ia], lo[ia]],
                        [lo[ib], lo[ib], hi[ib], hi[ib], lo[ib]], ":", color="0.4",
                        label="workspace box")
        ax.set_xlabel(f"{a} (m)")
        ax.set_ylabel(f"{b} (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(loc="best", fontsize=8)
    axes[0].set_title("from above")
    axes[1].set_title("from the side")
    fig.suptitle("Tool paths, slave base frame" + suffix)
    paths.append(os.path.join(args.out_dir, "task_paths.png"))
    fig.savefig(paths[-1], dpi=120)

    scale = params["force_scale"] if params and params["force_scale"] > 0 else 1.0
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(t, col["Fe_ee_z"], label="contact force F_z (truth)")
    ax.plot(t, col["Fe_ee_hat_z"], label="tool-force estimate F^_z", alpha=0.8)
    ax.plot(t, [-f / scale for f in col["Fm_render_z"]], "--",
            label=f"rendered at the master / force scale ({scale:g}), sign: on the environment",
            alpha=0.8)
    for a, b in clutched:
        ax.axvspan(a, b, color="C3", alpha=0.12, label="clutched" if a == clutched[0][0] else None)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("force (N)")
    ax.legend(loc="best", fontsize=8)
    ax.set_title("The tool's force, its estimate and what the operator felt" + suffix)
    paths.append(os.path.join(args.out_dir, "task_force.png"))
    fig.savefig(paths[-1], dpi=120)

    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    err = [1e3 * math.dist((col["xs_ee_x"][i], col["xs_ee_y"][i], col["xs_ee_z"][i]),
                           (col["xs_ee_ref_x"][i], col["xs_ee_ref_y"][i], col["xs_ee_ref_z"][i]))
           for i in range(len(t))]
    axes[0].plot(t, err)
    axes[0].set_ylabel("|tool - target| (mm)")
    axes[1].plot(t, [math.degrees(r) for r in col["ee_rot_err_rad"]])
    axes[1].set_ylabel("orientation error (deg)")
    axes[2].step(t, state, where="post")
    axes[2].set_yticks([0, 1, 2, 3, 4])
    axes[2].set_yticklabels(["disabled", "aligning", "following", "clutched", "cannot follow"],
                            fontsize=8)
    axes[2].set_xlabel("t (s)")
    for ax in axes:
        for a, b in clutched:
            ax.axvspan(a, b, color="C3", alpha=0.12)
    fig.suptitle("Tracking and the follow state" + suffix)
    paths.append(os.path.join(args.out_dir, "task_tracking.png"))
    fig.savefig(paths[-1], dpi=120)
    for p in paths:
        print(p)


if __name__ == "__main__":
    main()
