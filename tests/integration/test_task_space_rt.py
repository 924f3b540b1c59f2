#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Task-space teleoperation over DDS (docs/task_space.md): config/desk_to_arm6.yaml (a desk
device driving a 6-DOF arm in Cartesian space, 2:1, with a press, a clutch and the workspace
box) as a real master_node and slave_node pair over Fast DDS on loopback.

* lock-step (shared part): the pair's merged CSV equals teleop_sim's run byte for byte, the
  task-space columns included, and the bounds hold on it;
* real time (alone): the bounds of scripts/task_space_metrics.py --check hold on the merged CSV
  (tracking 2 mm and 2 degrees, clutched < 1 mm, re-engage 0.1 mm and 0.5 N, the press <= 2 %
  out of contact with the estimate within 15 %, rendered times the force scale, the box kept and
  felt), with no safety fault.

Usage: test_task_space_rt.py --bin-dir BUILD_DIR [--part all|alone|shared] [unittest args]
"""
import os
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nodes  # noqa: E402
from nodes import Workdir, free_domain, node_args  # noqa: E402

sys.path.insert(0, os.path.join(nodes.ROOT, "scripts"))
import task_space_metrics  # noqa: E402

CONFIG = os.path.join(nodes.ROOT, "config", "desk_to_arm6.yaml")
DURATION_S = 10.5
# The config's mapping (config/desk_to_arm6.yaml): force scale, delay, workspace box.
FORCE_SCALE = 0.1
DELAY_S = 0.01
BOX = ((0.3, -0.03, -0.2), (0.7, 0.03, 0.1))


class TaskSpacePair(unittest.TestCase):
    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def pair(self, clock, extra=()):
        domain = free_domain()
        m_csv, s_csv = self.w.file(f"m_{clock}.csv"), self.w.file(f"s_{clock}.csv")
        slave = self.w.start("slave_node", node_args(domain, clock, DURATION_S, s_csv, extra,
                                                     config=CONFIG))
        master = self.w.start("master_node", node_args(domain, clock, DURATION_S, m_csv, extra,
                                                       config=CONFIG))
        for p in (slave, master):
            self.assertEqual(p.wait(120), 0, p.stderr())
        run = self.w.file(f"run_{clock}.csv")
        merged = subprocess.run([sys.executable,
                                 os.path.join(nodes.ROOT, "scripts", "merge_node_csv.py"),
                                 m_csv, s_csv, "--out", run],
                                capture_output=True, text=True, timeout=120)
        self.assertEqual(merged.returncode, 0, merged.stderr)
        return run, master, slave

    def check_bounds(self, run, what):
        m = task_space_metrics.metrics(task_space_metrics.load(run), FORCE_SCALE, DELAY_S, *BOX)
        c, p = m["clutches"][0] if m["clutches"] else {}, m["presses"][0] if m["presses"] else {}
        print(f"\n{what}: tracking {1e3 * (m['tracking_rms_m'] or 0):.3f} mm, "
              f"{m['rotation_rms_deg'] or 0:.3f} deg; clutched {1e3 * c.get('span_m', 0):.3f} mm, "
              f"re-engage {1e3 * c.get('target_step_m', 0):.4f} mm {c.get('force_step_N', 0):.4f} N; "
              f"press {100 * p.get('out_of_contact', 1):.2f} % out, estimate "
              f"{100 * (p.get('estimate_error') or 0):.1f} %; box felt {m['box_felt_N']:.2f} N",
              file=sys.stderr)
        self.assertEqual(len(m["clutches"]), 1)
        self.assertEqual(len(m["presses"]), 1)
        self.assertGreater(m["box_clamped_ticks"], 50)
        self.assertEqual(task_space_metrics.violations(m), [])

    @nodes.shares_the_machine("lock-step runs in simulated time")
    def test_lock_step_equals_teleop_sim_and_meets_the_bounds(self):
        sim = self.w.file("sim.csv")
        r = subprocess.run([nodes.BIN["teleop_sim"], "--config", CONFIG, "--csv", sim, "--quiet"],
                           capture_output=True, text=True, timeout=120)
        if "needs a build with MuJoCo" in r.stderr:
            self.skipTest("built without MuJoCo")
        self.assertEqual(r.returncode, 0, r.stderr)
        run, _, _ = self.pair("lockstep")
        with open(run) as a, open(sim) as b:
            mine, theirs = a.read(), b.read()
        self.assertIn("follow_state", theirs.split("\n", 1)[0])
        self.assertEqual(mine, theirs, "the lock-step pair differs from teleop_sim")
        self.check_bounds(run, "lock-step task-space pair")

    def test_real_time_pair_meets_the_bounds(self):
        run, master, slave = self.pair("realtime", ["--rt-priority", "20"])
        for err in (master.stderr(), slave.stderr()):
            self.assertIn("safety: 0 fault(s)", err)
        self.check_bounds(run, "real-time task-space pair")


if __name__ == "__main__":
    nodes.main()
