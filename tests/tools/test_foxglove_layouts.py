#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""The shipped Foxglove layouts (config/foxglove/*.json) plot fields that exist: every path is
a telemetry topic's double array field of idl/teleop.idl, indexed inside the array (and inside
the joint count of the configs a layout is for), or one of its scalar fields; every panel is
placed in the layout tree; a 3D panel follows the tool frames' root; the generated layouts are
what scripts/make_layouts.py writes. (integration.liveview checks teleop.json
against a live pair's decoded samples.)"""
import json
import os
import re
import subprocess
import sys
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAYOUTS = os.path.join(ROOT, "config", "foxglove")
TOPICS = {"teleop/master_telemetry": "Telemetry", "teleop/slave_telemetry": "Telemetry"}
# A layout and the configs it goes with (docs/running.md "Live view"): its joints.
FOR_CONFIGS = {"teleop.json": ["paper.yaml", "mujoco_paper.yaml", "stiff_wall.yaml"],
               "arm2.json": ["arm2.yaml", "arm2_contact.yaml"], "arm3.json": ["arm3.yaml"],
               "desk_to_arm6.json": ["desk_to_arm6.yaml"]}


def idl_arrays(struct):
    text = open(os.path.join(ROOT, "idl", "teleop.idl")).read()
    body = re.search(r"struct %s \{(.*?)\n\};" % struct, text, re.S).group(1)
    return {m.group(1): int(m.group(2))
            for m in re.finditer(r"double (\w+)\[(\d+)\];", body)}


def idl_scalars(struct):
    text = open(os.path.join(ROOT, "idl", "teleop.idl")).read()
    body = re.search(r"struct %s \{(.*?)\n\};" % struct, text, re.S).group(1)
    return set(re.findall(r"^\s*(?:double|octet|boolean|unsigned long long|long long) (\w+);",
                          body, re.M))


def config_axes(name):
    text = open(os.path.join(ROOT, "config", name)).read()
    return int(re.search(r"(?m)^axes: *(\d+)", text).group(1))


def panels_in(tree):
    if isinstance(tree, str):
        return [tree]
    return panels_in(tree["first"]) + panels_in(tree["second"])


class Layouts(unittest.TestCase):
    def test_every_path_is_a_field_of_the_idl(self):
        files = sorted(f for f in os.listdir(LAYOUTS) if f.endswith(".json"))
        self.assertEqual(set(files), set(FOR_CONFIGS), "a layout without its configs")
        for name in files:
            with open(os.path.join(LAYOUTS, name)) as f:
                layout = json.load(f)
            axes = {config_axes(c) for c in FOR_CONFIGS[name]}
            self.assertEqual(len(axes), 1, name)
            joints = axes.pop()
            values = []
            for pid, panel in layout["configById"].items():
                if pid.startswith("3D!"):
                    # The recorder's tool frames hang off "world" (tool_frames.hpp).
                    self.assertEqual(panel["followTf"], "world", f"{name}: {pid}")
                    continue
                values += [p["value"] for p in panel["paths"]]
                if "xAxisPath" in panel:
                    values.append(panel["xAxisPath"]["value"])
            self.assertGreater(len(values), 0, name)
            for v in values:
                scalar = re.fullmatch(r"([\w/]+)\.(\w+)", v)
                if scalar:
                    topic, field = scalar.groups()
                    self.assertIn(topic, TOPICS, f"{name}: {v}")
                    self.assertIn(field, idl_scalars(TOPICS[topic]), f"{name}: {v}")
                    continue
                topic, field, index = re.fullmatch(r"([\w/]+)\.(\w+)\[(\d+)\]", v).groups()
                self.assertIn(topic, TOPICS, f"{name}: {v}")
                arrays = idl_arrays(TOPICS[topic])
                self.assertIn(field, arrays, f"{name}: {v}")
                self.assertLess(int(index), arrays[field], f"{name}: {v}")
                if arrays[field] == 6:  # a per-axis field: inside the config's joints
                    self.assertLess(int(index), joints, f"{name}: {v} ({joints} joints)")
            self.assertEqual(sorted(panels_in(layout["layout"])), sorted(layout["configById"]),
                             name)

    def test_the_arm_layouts_plot_every_joint(self):
        for name, joints in (("arm2.json", 2), ("arm3.json", 3)):
            with open(os.path.join(LAYOUTS, name)) as f:
                layout = json.load(f)
            for j in range(joints):
                self.assertIn(f"Plot!joint{j}", layout["configById"], name)
            torques = [p["value"] for p in layout["configById"]["Plot!torques"]["paths"]]
            for j in range(joints):
                self.assertIn(f"teleop/slave_telemetry.force_hat_N[{j}]", torques, name)

    def test_the_arm_layouts_are_generated(self):
        r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "make_layouts.py"),
                            "--check"], capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
