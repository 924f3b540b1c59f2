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
import json
import os
import shutil
import signal
import subprocess
import sys
import time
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
BOX = ((0.3, -0.03, -0.2), (0.7, 0.03, 0.1), 0.005)  # min, max, the soft band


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

    @nodes.shares_the_machine("lock-step runs in simulated time")
    def test_a_recording_has_both_tools_as_frame_transforms(self):
        # teleop_record derives foxglove.FrameTransforms (JSON) from each node's telemetry
        # (tools/teleop_record/tool_frames.hpp): one message per telemetry sample, the tool's
        # pose as the node sent it, for Foxglove's 3D panel. Read back with the MCAP reference
        # reader (tests/mcap/validate.mjs), which parses every JSON message.
        if shutil.which("node") is None or not os.path.isdir(
                os.path.join(nodes.ROOT, "tests", "mcap", "node_modules", "@mcap", "core")):
            self.skipTest("the MCAP reference reader is not installed (tests/mcap/install.sh)")
        domain = free_domain()
        mcap = self.w.file("frames.mcap")
        rec = self.w.start("teleop_record", ["--out", mcap, "--domain", str(domain), "--quiet"])
        nodes.wait_for_line(rec, r"^teleop_record: ready:", 30)
        wait = ["--wait-for-recorder"]
        slave = self.w.start("slave_node", node_args(domain, "lockstep", 1, None, wait,
                                                     config=CONFIG))
        master = self.w.start("master_node", node_args(domain, "lockstep", 1, None, wait,
                                                       config=CONFIG))
        for p in (slave, master, rec):
            self.assertEqual(p.wait(120), 0, p.stderr())
        decoded = self.w.file("decoded.json")
        r = subprocess.run(["node", os.path.join(nodes.ROOT, "tests", "mcap", "validate.mjs"),
                            mcap, "--decode-every", "100", "--decode-out", decoded],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        counts = json.loads(r.stdout)["topics"]
        for side in ("master", "slave"):
            self.assertEqual(counts[f"teleop/{side}_tool_frames"], 1000, counts)
        with open(decoded) as f:
            d = json.load(f)
        for side, tool in (("master", "master_tool"), ("slave", "slave_tool")):
            frames, telemetry = d[f"teleop/{side}_tool_frames"], d[f"teleop/{side}_telemetry"]
            self.assertEqual(len(frames), len(telemetry))
            for f, t in zip(frames, telemetry):
                by_child = {x["child_frame_id"]: x for x in f["transforms"]}
                self.assertEqual(by_child[f"{side}_base"]["parent_frame_id"], "world")
                x = by_child[tool]
                self.assertEqual(x["parent_frame_id"], f"{side}_base")
                for k, axis in enumerate("xyz"):
                    self.assertAlmostEqual(x["translation"][axis], t["tool_position_m"][k],
                                           places=8)
                w, qx, qy, qz = t["tool_orientation_wxyz"]
                self.assertAlmostEqual(x["rotation"]["w"], w, places=8)
                self.assertAlmostEqual(x["rotation"]["y"], qy, places=8)
                if side == "slave":
                    target = by_child["slave_target"]["translation"]
                    self.assertAlmostEqual(target["z"], t["tool_target_m"][2], places=8)

    def ctl(self, *args, stdin=None):
        r = subprocess.run([nodes.BIN["teleop_ctl"], *args, "--domain", str(self.domain),
                            "--timeout", "10"], capture_output=True, text=True, timeout=30,
                           input=stdin)
        return r.returncode, r.stdout + r.stderr

    def test_teleop_ctl_clutches_holds_and_rescales_a_running_pair(self):
        # The operator's commands over the DDS command topic to the real-time master: each is
        # applied (the run report counts them), the clutch and the hold are seen in the CSVs,
        # and no transition makes the slave's target jump.
        # The pair runs until the commands are done and is then ended by SIGINT (the run report
        # and the CSVs are the same): a fixed duration raced teleop_ctl's discovery on a loaded
        # machine (the master had finished before the script's participant found it).
        # The config's scripted clutch (5.5-7 s) is off: the button and the commanded clutch are
        # held together, so a release that came late (a slow discovery) went unseen in it.
        self.domain = free_domain()
        m_csv, s_csv = self.w.file("m_ctl.csv"), self.w.file("s_ctl.csv")
        no_script = ["--set", "master.device.operator.clutch_s=[]"]
        slave = self.w.start("slave_node", node_args(self.domain, "realtime", 120, s_csv,
                                                     no_script, config=CONFIG))
        master = self.w.start("master_node", node_args(self.domain, "realtime", 120, m_csv,
                                                       no_script, config=CONFIG))
        # The first telemetry may come before the slave's first sample (disabled): ask again.
        for _ in range(5):
            rc, out = self.ctl("status")
            self.assertEqual(rc, 0, out)
            if "follow state: following" in out:
                break
        self.assertIn("follow state: following (2): following", out)
        # One command, then a script of them over one participant (no discovery between).
        rc, out = self.ctl("clutch")
        self.assertEqual(rc, 0, out)
        self.assertIn("clutch: sent", out)
        script = "wait 0.3\nstatus\nrelease  # re-anchored\nwait 0.3\nscale 1.0\nwait 0.3\n" \
                 "hold\nwait 0.3\nfollow\n"
        rc, out = self.ctl("script", stdin=script)
        self.assertEqual(rc, 0, out)
        self.assertIn("follow state: clutched (3): clutched", out)
        for action in ("release", "scale", "hold", "follow"):
            self.assertIn(f"{action}: sent", out)
        steps = 5
        # Bad commands: one line naming the problem, exit 2, nothing sent.
        for args, stdin, problem in ((("scale", "0"), None, "scale needs a value in [0.001, 1000]"),
                                     (("hold", "3"), None, "hold takes no value"),
                                     (("script",), "clutch\nscale x\n", "line 2: 'x' is not a number"),
                                     (("script",), "wait 5000\n", "line 1: wait needs"),
                                     (("script",), "jump\n", "line 1: unknown command 'jump'")):
            rc, out = self.ctl(*args, stdin=stdin)
            self.assertEqual(rc, 2, out)
            self.assertIn(problem, out)
            self.assertEqual(len(out.strip().splitlines()), 1, out)
        time.sleep(0.5)  # a little following after the last command
        for p in (master, slave):
            p.signal(signal.SIGINT)
        for p in (slave, master):
            self.assertEqual(p.wait(30), 0, p.stderr())
            self.assertIn("stopped by signal", p.stderr())
        self.assertIn(f"operator: {steps} command(s) applied, 0 rejected", master.stderr())
        mh, mrows = nodes.read_csv(m_csv)
        sh, srows = nodes.read_csv(s_csv)
        clutch = [float(r[mh.index("clutch")]) for r in mrows]
        state = [int(float(r[sh.index("follow_state")])) for r in srows]
        target = [[float(r[sh.index(f"xs_ee_ref_{a}")]) for a in "xyz"] for r in srows]
        self.assertIn(1.0, clutch, "the commanded clutch never reached the master's controls")
        self.assertIn(3, state, "the slave never clutched")
        self.assertIn(0, state[100:], "the hold never disabled following")
        tool = [[float(r[sh.index(f"xs_ee_{a}")]) for a in "xyz"] for r in srows]
        dist = lambda a, b: sum((x - y) ** 2 for x, y in zip(a, b)) ** 0.5  # noqa: E731
        # Every re-engage (the clutch released, following resumed after the hold) re-anchors on
        # the tool's measured pose: the target starts on the tool, so the tool's error does not
        # step (the target moves by what the tool drifted from its held pose, up to its tracking
        # error; the scripted clutch's step is checked against issue 21's 0.1 mm elsewhere).
        engages = [i for i in range(1, len(state)) if state[i] == 2 and state[i - 1] != 2]
        self.assertGreaterEqual(len(engages), 3, state[:1])  # start, release, follow
        self.assertLessEqual(max(dist(target[i], tool[i]) for i in engages), 1e-4,
                             "a re-engage did not start on the tool")
        # While following (the scale change's anchor included) the target moves on smoothly.
        # (Entering a hold latches the tool's measured pose: a clutch-out during the press lets
        # the press go, by design.)
        # The step is counted per master sample used (peer_seq): in real time a tick may take
        # several samples at once after a late delivery, and the target then moves on by all of
        # them (0.58 mm in one tick, three samples, was seen on an idle machine).
        seq = [int(float(r[sh.index("peer_seq")])) for r in srows]
        following = [i for i in range(1, len(state)) if state[i] == 2 and state[i - 1] == 2]
        self.assertLess(max(dist(target[i], target[i - 1]) / max(1, seq[i] - seq[i - 1])
                            for i in following), 5e-4, "the target jumped while following")

    def test_real_time_pair_meets_the_bounds(self):
        run, master, slave = self.pair("realtime", ["--rt-priority", "20"])
        for err in (master.stderr(), slave.stderr()):
            self.assertIn("safety: 0 fault(s)", err)
        self.check_bounds(run, "real-time task-space pair")


if __name__ == "__main__":
    nodes.main()
