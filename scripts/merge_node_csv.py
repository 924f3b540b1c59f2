#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Merges a master_node CSV and a slave_node CSV (each with its side's contract columns and the
link columns) into one table with exactly teleop_sim's columns, aligned on the shared tick.

Usage: merge_node_csv.py MASTER.csv SLAVE.csv --out RUN.csv

Rows are joined on the `tick` column (both nodes count ticks from the shared start); ticks
only one side has are dropped. Exit code 2 with a one-line message on bad input.
"""
import argparse
import csv
import sys

QUANTITIES = ["xm", "xm_hat", "vm", "vm_hat", "xs", "xs_hat", "vs", "vs_hat", "Fh", "Fh_hat",
              "Fe", "Fe_hat", "um", "us", "s_hat", "Fe_rendered", "xm_d", "W_m",
              "W_s"]
# Written after the contract columns by a node whose device knows its end effector (the MuJoCo
# device), and kept after them, in this order, as teleop_sim writes them.
# Then the task-space path's (docs/task_space.md): the master's, then the slave's.
CARTESIAN = ["xm_ee_x", "xm_ee_y", "xm_ee_z", "Fh_ee_x", "Fh_ee_y", "Fh_ee_z",
             "xs_ee_x", "xs_ee_y", "xs_ee_z", "Fe_ee_x", "Fe_ee_y", "Fe_ee_z",
             "clutch", "Fm_render_x", "Fm_render_y", "Fm_render_z",
             "xs_ee_ref_x", "xs_ee_ref_y", "xs_ee_ref_z", "ee_rot_err_rad",
             "Fe_ee_hat_x", "Fe_ee_hat_y", "Fe_ee_hat_z", "follow_state"]


def fail(msg):
    print(f"merge_node_csv: {msg}", file=sys.stderr)
    sys.exit(2)


def load(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    if len(rows) < 2:
        fail(f"{path}: no rows")
    header = rows[0]
    if "tick" not in header or "t" not in header:
        fail(f"{path}: not a node CSV (no 'tick' or 't' column)")
    ti = header.index("tick")
    return header, {row[ti]: row for row in rows[1:]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("master")
    ap.add_argument("slave")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    mh, mrows = load(a.master)
    sh, srows = load(a.slave)
    link = ("t", "tick", "stamp_ns", "peer_seq", "peer_stamp_ns", "mode", "engagement")
    names = [h for h in mh + sh if h not in link and h not in CARTESIAN]
    axes = sorted({n.rsplit("_", 1)[1] for n in names if n.rsplit("_", 1)[-1].isdigit()})
    suffixes = [""] if not axes else [f"_{i}" for i in axes]
    columns = ["t"] + [q + s for s in suffixes for q in QUANTITIES]
    columns += [c for c in CARTESIAN if c in mh or c in sh]
    where = {}
    for c in columns[1:]:
        if c in mh:
            where[c] = (0, mh.index(c))
        elif c in sh:
            where[c] = (1, sh.index(c))
        else:
            fail(f"column {c} is in neither file")
    ticks = sorted(set(mrows) & set(srows), key=int)
    if not ticks:
        fail("the two files share no tick")
    with open(a.out, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        for t in ticks:
            pair = (mrows[t], srows[t])
            w.writerow([pair[0][mh.index("t")]] + [pair[src][i] for src, i in
                                                    (where[c] for c in columns[1:])])
    print(a.out)


if __name__ == "__main__":
    main()
