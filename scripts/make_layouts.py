#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Writes the Foxglove layouts of the manipulator runs, config/foxglove/arm2.json and arm3.json
(one per joint count of the shipped arm configs): every joint's position (master, the slave's
delayed reference, slave), every joint's external torque against its estimate on both sides,
both tools' paths (x and z against time, and the slave's z against x), the slave tool's contact
force, and each port's energy; and config/foxglove/desk_to_arm6.json (the task-space pair): both
tools in the 3D panel (the recorder's tool frames, tools/teleop_record/tool_frames.hpp), the
tool against its mapped target, the tool's force against its estimate and what the operator
felt, the follow state and the clutch. config/foxglove/teleop.json (the paper's Figs. 1-3, axis 0) is
kept by hand. Test tools.foxglove_layouts checks every shipped layout against the IDL and that
these files are what this script writes.

    scripts/make_layouts.py [--check]
"""
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MASTER, SLAVE = "teleop/master_telemetry", "teleop/slave_telemetry"


def path(topic, field, index, label):
    return {"value": "%s.%s[%d]" % (topic, field, index), "enabled": True,
            "timestampMethod": "receiveTime", "label": label}


def plot(title, paths, x_path=None):
    p = {"title": title, "paths": paths, "showXAxisLabels": True, "showYAxisLabels": True,
         "showLegend": True, "legendDisplay": "floating", "showPlotValuesInLegend": True,
         "isSynced": True, "xAxisVal": "timestamp", "sidebarDimension": 240,
         "followingViewWidth": 20}
    if x_path is not None:  # an x-y plot: one signal against another
        p["xAxisVal"] = "custom"
        p["xAxisPath"] = {"value": x_path, "enabled": True}
        p.pop("followingViewWidth")
    return p


def arm_layout(joints):
    panels = {}
    for j in range(joints):
        panels["Plot!joint%d" % j] = plot(
            "Joint %d - master, delayed master (slave's reference), slave [rad]" % (j + 1),
            [path(MASTER, "true_position_m", j, "master q_m"),
             path(SLAVE, "reference_position_m", j, "delayed master q_m^d"),
             path(SLAVE, "true_position_m", j, "slave q_s")])
    panels["Plot!torques"] = plot(
        "External joint torques and their estimates [N m]",
        [p for j in range(joints) for p in (
            path(SLAVE, "true_force_N", j, "slave tau_e%d" % (j + 1)),
            path(SLAVE, "force_hat_N", j, "slave tau_e%d estimate" % (j + 1)),
            path(MASTER, "true_force_N", j, "master tau_h%d" % (j + 1)),
            path(MASTER, "force_hat_N", j, "master tau_h%d estimate" % (j + 1)))])
    panels["Plot!toolpaths"] = plot(
        "Tool paths x and z [m]",
        [path(MASTER, "ee_position_m", 0, "master tool x"),
         path(MASTER, "ee_position_m", 2, "master tool z"),
         path(SLAVE, "ee_position_m", 0, "slave tool x"),
         path(SLAVE, "ee_position_m", 2, "slave tool z")])
    panels["Plot!slavexz"] = plot(
        "Slave tool path, z against x [m]",
        [path(SLAVE, "ee_position_m", 2, "slave tool z")],
        x_path="%s.ee_position_m[0]" % SLAVE)
    panels["Plot!contact"] = plot(
        "Slave tool force on the environment [N]",
        [path(SLAVE, "ee_force_N", 0, "F_x"), path(SLAVE, "ee_force_N", 2, "F_z")])
    panels["Plot!energy"] = plot(
        "Passivity observer - each port's energy W [J] (joint 1)",
        [path(MASTER, "energy_margin_J", 0, "master port W_m"),
         path(SLAVE, "energy_margin_J", 0, "slave port W_s")])
    ids = list(panels)
    # Joints in a column on the left; the rest in a column on the right.
    def column(items):
        if len(items) == 1:
            return items[0]
        return {"first": items[0], "second": column(items[1:]), "direction": "column"}
    joints_ids = [i for i in ids if i.startswith("Plot!joint")]
    rest = [i for i in ids if not i.startswith("Plot!joint")]
    return {"configById": panels, "globalVariables": {}, "userNodes": {},
            "linkedGlobalVariables": [], "playbackConfig": {"speed": 1},
            "layout": {"first": column(joints_ids), "second": column(rest), "direction": "row",
                       "splitPercentage": 45}}


def scalar(topic, field, label):
    return {"value": "%s.%s" % (topic, field), "enabled": True,
            "timestampMethod": "receiveTime", "label": label}


def task_layout():
    panels = {
        "3D!tools": {
            "followTf": "world", "followMode": "follow-pose",
            "cameraState": {"distance": 1.6, "perspective": True, "phi": 55.0,
                            "thetaOffset": 35.0, "targetOffset": [0.3, -0.25, -0.1],
                            "target": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
                            "fovy": 45.0, "near": 0.01, "far": 100.0},
            "scene": {"enableStats": False},
            "transforms": {"showLabel": True, "axisScale": 1.0},
            "topics": {}, "layers": {}},
    }
    panels["Plot!tool"] = plot(
        "Slave tool against its mapped target, y and z [m]",
        [path(SLAVE, "tool_target_m", 1, "target y"), path(SLAVE, "tool_position_m", 1, "tool y"),
         path(SLAVE, "tool_target_m", 2, "target z"), path(SLAVE, "tool_position_m", 2, "tool z")])
    panels["Plot!force"] = plot(
        "Tool force z: truth, estimate, rendered at the master (force-scaled) [N]",
        [path(SLAVE, "ee_force_N", 2, "contact F_z (truth)"),
         path(SLAVE, "tool_force_N", 2, "estimate F^_z"),
         path(MASTER, "tool_force_N", 2, "rendered at the master")])
    panels["Plot!follow"] = plot(
        "Follow state (0 disabled .. 2 following, 3 clutched, 4 cannot follow) and clutch",
        [scalar(SLAVE, "follow_state", "slave follow state"),
         scalar(MASTER, "clutch", "master clutch")])
    ids = list(panels)
    return {"configById": panels, "globalVariables": {}, "userNodes": {},
            "linkedGlobalVariables": [], "playbackConfig": {"speed": 1},
            "layout": {"first": ids[0],
                       "second": {"first": ids[1], "second": {"first": ids[2], "second": ids[3],
                                                              "direction": "column"},
                                  "direction": "column"},
                       "direction": "row", "splitPercentage": 50}}


LAYOUTS = {"arm2.json": lambda: arm_layout(2), "arm3.json": lambda: arm_layout(3),
           "desk_to_arm6.json": task_layout}


def main():
    check = sys.argv[1:] == ["--check"]
    if sys.argv[1:] not in ([], ["--check"]):
        print("make_layouts.py: usage: make_layouts.py [--check]", file=sys.stderr)
        return 2
    bad = 0
    for name, make in LAYOUTS.items():
        text = json.dumps(make(), indent=2) + "\n"
        target = os.path.join(ROOT, "config", "foxglove", name)
        if check:
            with open(target) as f:
                if f.read() != text:
                    print("make_layouts.py: %s is not what this script writes" % target,
                          file=sys.stderr)
                    bad = 1
        else:
            with open(target, "w") as f:
                f.write(text)
            print(target)
    return bad


if __name__ == "__main__":
    sys.exit(main())
