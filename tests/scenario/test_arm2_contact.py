#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""arm2 on MuJoCo's table (docs/stiff_contact.md "Manipulators"), teleop_sim as a real
subprocess on config/arm2_contact.yaml, measured by scripts/task_space_metrics.py:

- the task-space contact law keeps the tool on the table while it presses and slides: out of
  contact for at most 2 % of the press, at most 1 make-or-break per second, the contact-torque
  estimate (50 ms averages) within 15 % RMS of the device's truth, and the tool following its
  target along the table;
- the same press under the paper's law (the mechanism removed) bounces and misses the bounds.

Usage: test_arm2_contact.py --binary path/to/teleop_sim [unittest args]
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import task_space_metrics  # noqa: E402

CONFIG = os.path.join(ROOT, "config", "arm2_contact.yaml")
BINARY = None


class Arm2Contact(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def run_config(self, *overrides):
        path = os.path.join(self.tmp.name, "run.csv")
        sets = [a for o in overrides for a in ("--set", o)]
        subprocess.run([BINARY, "--config", CONFIG, "--csv", path, *sets], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
        d = task_space_metrics.load(path)
        return d, task_space_metrics.metrics(d, 1.0, 0.05, [-1e9] * 3, [1e9] * 3)

    def test_the_contact_law_keeps_the_tool_on_the_table(self):
        d, m = self.run_config()
        self.assertEqual(task_space_metrics.contact_violations(m), [])
        self.assertEqual(len(m["presses"]), 1)
        p = m["presses"][0]
        self.assertGreater(p["to_s"] - p["from_s"], 9.0, "one press over the run")
        self.assertLess(p["mean_force_z_N"], -5.0, "a firm press")
        # It slides: along the table the tool follows its target (the master's tool), within
        # 15 mm, over a stroke of more than 10 cm.
        press = [k for k, t in enumerate(d["t"]) if p["from_s"] <= t <= p["to_s"]]
        xs = [d["xs_ee_x"][k] for k in press]
        err = [d["xs_ee_x"][k] - d["xs_ee_ref_x"][k] for k in press]
        self.assertGreater(max(xs) - min(xs), 0.10)
        self.assertLess(max(abs(e) for e in err), 0.015)
        self.assertLess(math.sqrt(sum(e * e for e in err) / len(err)), 0.008)

    def test_under_the_papers_law_the_tool_bounces(self):
        _, m = self.run_config("scheme=paper")
        v = task_space_metrics.contact_violations(m)
        self.assertTrue(any("out of contact" in line for line in v), v)
        self.assertTrue(any("make-or-break" in line for line in v), v)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--binary", required=True)
    args, rest = parser.parse_known_args()
    BINARY = os.path.abspath(args.binary)
    unittest.main(argv=[sys.argv[0], *rest])
