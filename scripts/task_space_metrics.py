#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Issue 21's measures of a task-space run (docs/task_space.md), from a CSV with teleop_sim's
columns (teleop_sim's own, scripts/merge_node_csv.py's merge of two node files, or
teleop_record's export):

* free motion while following (no contact within 0.2 s): the tool against its mapped target,
  RMS, in position and orientation;
* every clutch: how far the tool moved while clutched, the target's step in the tick of
  re-engage, the master's rendered-force step as it feels the re-engage (the largest step over
  the following 0.3 s);
* every press (the target held more than 5 mm into the surface, along the contact force, for
  more than 0.5 s; from 0.2 s after the touch): the ticks out of contact, the tool-force estimate against the true contact force (50 ms averages, relative
  RMS), and the force the master rendered against force_scale times the estimate one delay
  earlier (the means); the contact's make-or-break events per second, and the contact-torque estimate against the
  truth over the joints (50 ms averages, relative RMS);
* the workspace box: how far the tool went outside it, and the force felt back along y while
  the target was held on a y face (or in its soft band, task_space.mapping.workspace.soft_m).

Usage: task_space_metrics.py RUN.csv --config YAML [--set K=V ...] [--check]
       task_space_metrics.py RUN.csv --force-scale S --delay-s D --box-min X Y Z --box-max X Y Z
       [--check]
(with --config, the force scale, the slave -> master delay and the box come from the run's
task_space.mapping and link; the other options override them)
--check exits 1 naming every bound missed: 2 mm and 2 degrees RMS, 1 mm clutched, 0.1 mm and
0.5 N at the re-engage, 2 % out of contact, 15 % estimate error, the rendered force within 5 % of
force_scale times the estimate, the tool inside the box and the box felt (> 0.5 N).
--check-contact checks the presses only, against issue 20's bounds for a manipulator on a
surface (docs/stiff_contact.md): 2 % out of contact, 1 make-or-break per second, the contact-torque
estimate (50 ms averages, over the joints) within 15 % RMS.
Exit 2 with a one-line message on bad input.
"""
import argparse
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python",
                                "teleop"))
import run_config  # noqa: E402

COLUMNS = ["t", "follow_state", "clutch", "ee_rot_err_rad"] + [
    f"{q}_{a}" for q in ("xs_ee", "xs_ee_ref", "Fe_ee", "Fe_ee_hat", "Fm_render")
    for a in "xyz"]
FOLLOWING, CLUTCHED = 2, 3


def fail(msg):
    print(f"task_space_metrics: {msg}", file=sys.stderr)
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
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        fail(f"{path}: not a task-space run (no column {missing[0]})")
    # The per-joint contact torques too, where the run has them (Fe_0, Fe_hat_0, ...).
    joints = [c for c in header if c.startswith("Fe_") and c[3:].isdigit()]
    joints += [c for c in header if c.startswith("Fe_hat_") and c[7:].isdigit()]
    idx = {c: header.index(c) for c in COLUMNS + joints}
    try:
        return {c: [float(r[i]) for r in rows[1:]] for c, i in idx.items()}
    except (ValueError, IndexError):
        fail(f"{path}: a row is short or not numbers")


def vec(d, q, i):
    return (d[q + "_x"][i], d[q + "_y"][i], d[q + "_z"][i])


def dist(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def norm(a):
    return math.sqrt(sum(x * x for x in a))


def joint_estimate_error(d, first, end, block):
    """The contact-torque estimate against the truth (Fe_j, Fe_hat_j over the joints), 50 ms
    averages over ticks first..end: the error's RMS over the truth's, both over every joint
    (a joint that carries almost no torque does not make it a ratio of two small numbers);
    None without the columns."""
    err = ref = 0.0
    j = 0
    while f"Fe_{j}" in d and f"Fe_hat_{j}" in d:
        for b in range(first, end - block, block):
            f = sum(d[f"Fe_{j}"][k] for k in range(b, b + block)) / block
            fh = sum(d[f"Fe_hat_{j}"][k] for k in range(b, b + block)) / block
            err += (fh - f) ** 2
            ref += f * f
        j += 1
    return math.sqrt(err / ref) if ref > 0.0 else None


def metrics(d, force_scale, delay_s, box_min, box_max, box_soft=0.0):
    t = d["t"]
    n = len(t)
    dt = (t[-1] - t[0]) / (n - 1) if n > 1 else 0.001
    delay = max(1, round(delay_s / dt))
    window = max(1, round(0.2 / dt))
    contact = [norm(vec(d, "Fe_ee", i)) > 0.0 for i in range(n)]
    # Ticks with contact within 0.2 s either side: a prefix count of contacts.
    prefix = [0]
    for c in contact:
        prefix.append(prefix[-1] + (1 if c else 0))
    near = [prefix[min(n, i + window)] - prefix[max(0, i - window)] > 0 for i in range(n)]
    m = {}
    sq = rot = 0.0
    free = 0
    for i in range(n):
        if t[i] < 0.6 or d["follow_state"][i] != FOLLOWING or near[i]:
            continue
        sq += dist(vec(d, "xs_ee", i), vec(d, "xs_ee_ref", i)) ** 2
        rot += d["ee_rot_err_rad"][i] ** 2
        free += 1
    m["free_ticks"] = free
    m["tracking_rms_m"] = math.sqrt(sq / free) if free else None
    m["rotation_rms_deg"] = math.degrees(math.sqrt(rot / free)) if free else None

    clutches = []
    start = None
    for i in range(1, n):
        s, p = d["follow_state"][i], d["follow_state"][i - 1]
        if s == CLUTCHED and p != CLUTCHED:
            start = i
        if s == FOLLOWING and p == CLUTCHED and start is not None:
            span = max(dist(vec(d, "xs_ee", k), vec(d, "xs_ee", start)) for k in range(start, i))
            steps = [dist(vec(d, "Fm_render", k), vec(d, "Fm_render", k - 1))
                     for k in range(i, min(n, i + round(0.3 / dt)))]
            clutches.append({"from_s": t[start], "to_s": t[i], "span_m": span,
                             "target_step_m": dist(vec(d, "xs_ee_ref", i), vec(d, "xs_ee_ref", i - 1)),
                             "force_step_N": max(steps) if steps else 0.0})
            start = None
    m["clutches"] = clutches

    # A press: the target held more than 5 mm beyond the tool along the contact force (into the
    # surface) for more than 0.5 s; measured from 0.2 s after the first touch in it to its end.
    total = [sum(vec(d, "Fe_ee", i)[k] for i in range(n)) for k in range(3)]
    into = [x / norm(total) for x in total] if norm(total) > 0 else [0.0, 0.0, -1.0]
    pressing = [sum((r - x) * u for r, x, u in zip(vec(d, "xs_ee_ref", i), vec(d, "xs_ee", i), into))
                > 0.005 for i in range(n)]
    presses = []
    block = max(1, round(0.05 / dt))
    i = 0
    while i < n:
        if not pressing[i]:
            i += 1
            continue
        end = i
        while end < n and pressing[end]:
            end += 1
        touch = next((k for k in range(i, end) if contact[k]), None)
        if touch is not None and t[end - 1] - t[i] > 0.5 and touch + window < end:
            first = touch + window
            out = sum(1 for k in range(first, end) if not contact[k])
            err = ref = rendered = expected = 0.0
            blocks = 0
            for b in range(first, end - block, block):
                f = sum(d["Fe_ee_z"][k] for k in range(b, b + block)) / block
                fh = sum(d["Fe_ee_hat_z"][k] for k in range(b, b + block)) / block
                err += (fh - f) ** 2
                ref += f * f
                if b + block + delay <= n:
                    rendered += sum(d["Fm_render_z"][k + delay] for k in range(b, b + block)) / block
                    expected += -force_scale * fh
                blocks += 1
            # Make-or-break events: the contact's changes of state within the press.
            changes = sum(1 for k in range(first + 1, end) if contact[k] != contact[k - 1])
            presses.append({"from_s": t[first], "to_s": t[end - 1],
                            "out_of_contact": out / max(1, end - first),
                            "make_or_break_per_s": changes / max(dt, t[end - 1] - t[first]),
                            "joint_estimate_error": joint_estimate_error(d, first, end, block),
                            "mean_force_z_N": -math.sqrt(ref / blocks) if blocks else 0.0,
                            "estimate_error": math.sqrt(err / ref) if ref > 0 else None,
                            "rendered_z_N": rendered / blocks if blocks else 0.0,
                            "expected_z_N": expected / blocks if blocks else 0.0})
        i = end
    m["presses"] = presses

    outside = 0.0
    felt = 0.0
    clamped = 0
    for i in range(n):
        p = vec(d, "xs_ee", i)
        outside = max(outside, max(lo - x for lo, x in zip(box_min, p)),
                      max(x - hi for hi, x in zip(box_max, p)))
        y = d["xs_ee_ref_y"][i]
        band = max(box_soft, 1e-9)  # a face, or its soft band (the target slowing to it)
        on_face = y > box_max[1] - band or y < box_min[1] + band
        if d["follow_state"][i] == FOLLOWING and on_face and i + delay < n:
            clamped += 1
            felt = max(felt, -math.copysign(1.0, y - 0.5 * (box_min[1] + box_max[1]))
                       * d["Fm_render_y"][i + delay])
    m["box_outside_m"] = outside
    m["box_clamped_ticks"] = clamped
    m["box_felt_N"] = felt
    return m


def contact_violations(m):
    """Issue 20's bounds for a manipulator pressing on a surface: in every press at most 2 %
    of the ticks out of contact, at most 1 make-or-break per second, the contact torques
    estimated (50 ms averages) within 15 % RMS."""
    v = []
    if not m["presses"]:
        v.append("no press")
    for p in m["presses"]:
        if p["out_of_contact"] > 0.02:
            v.append(f"press at {p['from_s']:.3f} s: {100 * p['out_of_contact']:.1f} % out of contact")
        if p["make_or_break_per_s"] > 1.0:
            v.append(f"press at {p['from_s']:.3f} s: {p['make_or_break_per_s']:.1f} make-or-breaks/s")
        e = p["joint_estimate_error"]
        if e is None or e > 0.15:
            v.append(f"press at {p['from_s']:.3f} s: joint torque estimate off by {e}")
    return v


def violations(m):
    v = []
    if m["tracking_rms_m"] is None:
        v.append("no free motion while following")
    else:
        if m["tracking_rms_m"] > 0.002:
            v.append(f"free-motion tracking {1e3 * m['tracking_rms_m']:.3f} mm RMS > 2 mm")
        if m["rotation_rms_deg"] > 2.0:
            v.append(f"free-motion orientation {m['rotation_rms_deg']:.3f} deg RMS > 2 deg")
    if not m["clutches"]:
        v.append("no clutch-out and clutch-in")
    for c in m["clutches"]:
        if c["span_m"] >= 0.001:
            v.append(f"clutch at {c['from_s']:.3f} s: the tool moved {1e3 * c['span_m']:.3f} mm")
        if c["target_step_m"] > 1e-4:
            v.append(f"re-engage at {c['to_s']:.3f} s: target step {1e3 * c['target_step_m']:.4f} mm")
        if c["force_step_N"] > 0.5:
            v.append(f"re-engage at {c['to_s']:.3f} s: rendered force step {c['force_step_N']:.3f} N")
    if not m["presses"]:
        v.append("no press")
    for p in m["presses"]:
        if p["out_of_contact"] > 0.02:
            v.append(f"press at {p['from_s']:.3f} s: {100 * p['out_of_contact']:.1f} % out of contact")
        if p["estimate_error"] is None or p["estimate_error"] > 0.15:
            v.append(f"press at {p['from_s']:.3f} s: estimate off by {p['estimate_error']}")
        if abs(p["rendered_z_N"] - p["expected_z_N"]) > 0.05 * abs(p["expected_z_N"]):
            v.append(f"press at {p['from_s']:.3f} s: rendered {p['rendered_z_N']:.3f} N, "
                     f"force_scale x estimate {p['expected_z_N']:.3f} N")
    if m["box_outside_m"] > 0.0:
        v.append(f"the tool left its box by {1e3 * m['box_outside_m']:.3f} mm")
    if m["box_clamped_ticks"] > 0 and m["box_felt_N"] <= 0.5:
        v.append(f"the box was felt at {m['box_felt_N']:.2f} N only")
    return v


def config_parameters(args):
    """The run's task-space parameters from --config/--set (run_config.add_arguments), None
    without --config; exits 2 naming the problem."""
    if args.config:
        try:
            return run_config.task_space_parameters(args.config, args.set)
        except run_config.ConfigProblem as e:
            fail(str(e))
    if args.set:
        fail("--set needs --config")
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    run_config.add_arguments(ap)
    ap.add_argument("--force-scale", type=float)
    ap.add_argument("--delay-s", type=float, help="slave -> master delay")
    ap.add_argument("--box-min", type=float, nargs=3)
    ap.add_argument("--box-max", type=float, nargs=3)
    ap.add_argument("--json", metavar="FILE", help="also write the measures as JSON")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--check-contact", action="store_true",
                    help="check the presses only, against issue 20's manipulator bounds")
    a = ap.parse_args()
    p = config_parameters(a) or {}
    given = {"force_scale": a.force_scale, "delay_s": a.delay_s, "box_min_m": a.box_min,
             "box_max_m": a.box_max}
    p.update({k: v for k, v in given.items() if v is not None})
    missing = [k for k in given if k not in p]
    if missing:
        fail(f"give --config or --{missing[0].replace('_m', '').replace('_', '-')}")
    m = metrics(load(a.csv), p["force_scale"], p["delay_s"], p["box_min_m"], p["box_max_m"],
                p.get("box_soft_m", 0.0))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(m, f, indent=1)
    if m["tracking_rms_m"] is not None:
        print(f"free motion: {1e3 * m['tracking_rms_m']:.3f} mm, {m['rotation_rms_deg']:.3f} deg "
              f"RMS over {m['free_ticks']} ticks")
    for c in m["clutches"]:
        print(f"clutch {c['from_s']:.3f}-{c['to_s']:.3f} s: the tool moved {1e3 * c['span_m']:.3f} mm; "
              f"re-engage: target {1e3 * c['target_step_m']:.4f} mm, rendered {c['force_step_N']:.4f} N")
    for p in m["presses"]:
        print(f"press {p['from_s']:.3f}-{p['to_s']:.3f} s: {p['mean_force_z_N']:.2f} N RMS, "
              f"{100 * p['out_of_contact']:.2f} % out of contact, estimate "
              f"{100 * (p['estimate_error'] or 0):.1f} % RMS, rendered {p['rendered_z_N']:.3f} N "
              f"(force_scale x estimate {p['expected_z_N']:.3f} N), "
              f"{p['make_or_break_per_s']:.1f} make-or-breaks/s, joint torque estimate "
              f"{100 * (p['joint_estimate_error'] or 0):.1f} % RMS")
    print(f"box: outside by {1e3 * max(0.0, m['box_outside_m']):.2f} mm at most; "
          f"{m['box_clamped_ticks']} ticks on a y face, felt {m['box_felt_N']:.2f} N")
    if a.check or a.check_contact:
        v = (violations(m) if a.check else []) + (contact_violations(m) if a.check_contact else [])
        for line in v:
            print(f"task_space_metrics: {line}", file=sys.stderr)
        sys.exit(1 if v else 0)


if __name__ == "__main__":
    main()
