#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""master_node and slave_node as real processes over Fast DDS (loopback profile).

Usage: test_nodes.py --bin-dir BUILD_DIR [--part all|alone|shared] [unittest args]
"""
import math
import os
import re
import signal
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nodes  # noqa: E402
from nodes import PAPER, Workdir, columns, free_domain, node_args, read_csv  # noqa: E402


def run_sim(workdir, duration, extra=()):
    out = workdir.file("sim.csv")
    r = subprocess.run([nodes.BIN["teleop_sim"], "--config", PAPER, "--duration", str(duration),
                        "--csv", out, "--quiet", *extra], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    return out


def assert_phases(test, proc, realtime):
    """The run report's start-up and exit lines are there and add up: each phase non-negative,
    the phases summing to the total (to rounding), the total under the bounds a run on this
    machine stays within, and in real time the master's start lead (kStartLeadNs, 100 ms)."""
    text = proc.stderr()
    m = re.search(r": start-up: ([0-9.]+) s from process start to tick 0 \(to main ([0-9.]+), "
                  r"config and device ([0-9.]+), DDS entities ([0-9.]+), discovery and handshake "
                  r"([0-9.]+), start lead ([0-9.]+)\)", text)
    test.assertIsNotNone(m, text)
    total, *parts = (float(g) for g in m.groups())
    test.assertGreater(total, 0.0, text)
    test.assertLess(total, 30.0, text)
    test.assertAlmostEqual(sum(parts), total, delta=0.011, msg=text)
    if realtime and proc.name == "master_node":
        test.assertGreaterEqual(parts[-1], 0.05, text)
        test.assertLess(parts[-1], 0.2, text)
    elif not realtime:
        test.assertLess(parts[-1], 0.01, text)  # lock-step: tick 0 is the handshake's end
    m = re.search(r": exit: ([0-9.]+) s from the last tick to the end of main \(report "
                  r"([0-9.]+), acknowledgements ([0-9.]+), DDS deletion ([0-9.]+)\)", text)
    test.assertIsNotNone(m, text)
    total, *parts = (float(g) for g in m.groups())
    test.assertLess(total, 10.0, text)
    test.assertLessEqual(sum(parts), total + 0.002, text)


class LockStep(unittest.TestCase):
    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def run_pair(self, duration, slave_first=True, gap_s=0.0, domain=None):
        domain = domain or free_domain()
        m_csv, s_csv = self.w.file(f"m{domain}.csv"), self.w.file(f"s{domain}.csv")
        order = [("slave_node", s_csv), ("master_node", m_csv)]
        if not slave_first:
            order.reverse()
        procs = []
        for name, path in order:
            procs.append(self.w.start(name, node_args(domain, "lockstep", duration, path)))
            time.sleep(gap_s)
        for p in procs:
            self.assertEqual(p.wait(120), 0, p.stderr())
        return m_csv, s_csv, procs

    def assert_equal_to_sim(self, m_csv, s_csv, sim_csv):
        for path in (m_csv, s_csv):
            self.assertIsNone(nodes.sim_mismatch(path, sim_csv))

    def test_lockstep_pair_equals_teleop_sim_exactly(self):
        sim = run_sim(self.w, 6)
        m_csv, s_csv, procs = self.run_pair(6)
        self.assert_equal_to_sim(m_csv, s_csv, sim)
        for p in procs:
            self.assertIn("finished after 6000 ticks", p.stderr())
            assert_phases(self, p, realtime=False)
            self.assertIn(" 0 lost", p.stderr())

    def test_start_order_does_not_matter(self):
        sim = run_sim(self.w, 2)
        for slave_first in (True, False):
            with self.subTest(slave_first=slave_first):
                m_csv, s_csv, _ = self.run_pair(2, slave_first=slave_first, gap_s=1.0)
                self.assert_equal_to_sim(m_csv, s_csv, sim)

    def test_three_axes_over_dds_equal_teleop_sim(self):
        # Every topic, the telemetry and the CSVs carry N axes: the 3-axis pair is the 3-axis
        # in-process run exactly (whose axes each equal their own 1-axis run: test_scenario).
        three = os.path.join(nodes.ROOT, "config", "three_axis.yaml")
        out = self.w.file("sim3.csv")
        r = subprocess.run([nodes.BIN["teleop_sim"], "--config", three, "--duration", "2",
                            "--csv", out, "--quiet"], capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        domain = free_domain()
        m_csv, s_csv = self.w.file("m3.csv"), self.w.file("s3.csv")
        procs = [self.w.start(name, ["--config", three, "--clock", "lockstep", "--duration", "2",
                                     "--domain", str(domain), "--quiet", "--csv", path])
                 for name, path in (("slave_node", s_csv), ("master_node", m_csv))]
        for p in procs:
            self.assertEqual(p.wait(120), 0, p.stderr())
        self.assert_equal_to_sim(m_csv, s_csv, out)
        self.assertIn("xs_2", read_csv(s_csv)[0])

    def test_wave_schemes_over_dds_equal_teleop_sim(self):
        # The waves cross in MasterState.wave / SlaveState.wave: the stiff wall under the wave
        # schemes over DDS is the in-process run exactly (a lost or zeroed wave would differ).
        stiff = os.path.join(nodes.ROOT, "config", "stiff_wall.yaml")
        paper = self.w.file("sim_paper.csv")
        subprocess.run([nodes.BIN["teleop_sim"], "--config", stiff, "--duration", "3",
                        "--csv", paper, "--quiet"], check=True, timeout=60)
        for scheme in ("wave", "wave_contact"):
            with self.subTest(scheme=scheme):
                out = self.w.file(f"sim_{scheme}.csv")
                r = subprocess.run([nodes.BIN["teleop_sim"], "--config", stiff, "--duration",
                                    "3", "--set", f"scheme={scheme}", "--csv", out, "--quiet"],
                                   capture_output=True, text=True, timeout=60)
                self.assertEqual(r.returncode, 0, r.stderr)
                domain = free_domain()
                m_csv, s_csv = self.w.file(f"m_{scheme}.csv"), self.w.file(f"s_{scheme}.csv")
                procs = [self.w.start(name, ["--config", stiff, "--clock", "lockstep",
                                             "--duration", "3", "--set", f"scheme={scheme}",
                                             "--domain", str(domain), "--quiet", "--csv", path])
                         for name, path in (("slave_node", s_csv), ("master_node", m_csv))]
                for p in procs:
                    self.assertEqual(p.wait(120), 0, p.stderr())
                self.assert_equal_to_sim(m_csv, s_csv, out)
                # And a wave scheme is not the paper's: the rendered force differs.
                self.assertNotEqual(read_csv(paper)[1], read_csv(out)[1])

    def test_no_peer_message_names_ros_discovery_server_when_it_is_set(self):
        # Fast DDS makes a default-discovery participant a client of that variable's server
        # (docs/discovery.md): with none there, the pair cannot meet, and the message says why.
        os.environ["ROS_DISCOVERY_SERVER"] = "127.0.0.1:9"
        try:
            master = self.w.start("master_node", node_args(free_domain(), "lockstep", 1,
                                                           peer_timeout=1))
        finally:
            del os.environ["ROS_DISCOVERY_SERVER"]
        self.assertEqual(master.wait(20), 1, master.stderr())
        self.assertIn("no slave_node found", master.stderr())
        self.assertIn("ROS_DISCOVERY_SERVER is set", master.stderr())

    def test_mujoco_devices_over_dds_equal_teleop_sim(self):
        # driver: mujoco on both sides: the nodes and teleop_sim build the same MuJoCo devices
        # with the same factory, so the lock-step pair is teleop_sim's run sample for sample,
        # the Cartesian truth columns included (the 1-DOF paper wall, and arm2's table).
        for name, cartesian in (("mujoco_paper.yaml", "Fe_ee_x"), ("arm2.yaml", "Fe_ee_z")):
            with self.subTest(config=name):
                cfg = os.path.join(nodes.ROOT, "config", name)
                out = self.w.file(f"sim_{name}.csv")
                r = subprocess.run([nodes.BIN["teleop_sim"], "--config", cfg, "--duration", "2",
                                    "--csv", out, "--quiet"], capture_output=True, text=True,
                                   timeout=60)
                if "needs a build with MuJoCo" in r.stderr:
                    self.skipTest("built without MuJoCo")
                self.assertEqual(r.returncode, 0, r.stderr)
                domain = free_domain()
                m_csv, s_csv = self.w.file(f"m_{name}.csv"), self.w.file(f"s_{name}.csv")
                procs = [self.w.start(node, ["--config", cfg, "--clock", "lockstep",
                                             "--duration", "2", "--domain", str(domain),
                                             "--quiet", "--csv", path])
                         for node, path in (("slave_node", s_csv), ("master_node", m_csv))]
                for p in procs:
                    self.assertEqual(p.wait(120), 0, p.stderr())
                self.assert_equal_to_sim(m_csv, s_csv, out)
                self.assertIn(cartesian, read_csv(s_csv)[0])
                self.assertIn("xm_ee_x", read_csv(m_csv)[0])
                # merge_node_csv.py rebuilds teleop_sim's file, Cartesian columns included.
                merged = self.w.file(f"run_{name}.csv")
                r = subprocess.run([sys.executable, os.path.join(nodes.ROOT, "scripts",
                                                                 "merge_node_csv.py"),
                                    m_csv, s_csv, "--out", merged], capture_output=True,
                                   text=True, timeout=60)
                self.assertEqual(r.returncode, 0, r.stderr)
                with open(merged) as a, open(out) as b:
                    self.assertEqual(a.read(), b.read())

    def test_a_killed_peer_is_reported_not_waited_for_forever(self):
        domain = free_domain()
        master = self.w.start("master_node", node_args(domain, "lockstep", 600, peer_timeout=2))
        slave = self.w.start("slave_node", node_args(domain, "lockstep", 600))
        time.sleep(2.0)
        slave.signal(signal.SIGKILL)
        rc = master.wait(30)
        self.assertEqual(rc, 1, master.stderr())
        self.assertRegex(master.stderr(), r"master_node: lost slave_node: no sample for its tick")


class RealTime(unittest.TestCase):
    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def test_mujoco_devices_in_real_time(self):
        # config/mujoco_paper.yaml's MuJoCo devices on their nodes' real-time clocks: every tick
        # is run and recorded with the Cartesian truth, the force estimates converge as in the
        # linear run, and the slave's F_e truth is the 150 N/m wall of its own state.
        cfg = os.path.join(nodes.ROOT, "config", "mujoco_paper.yaml")
        domain = free_domain()
        dur = 4
        m_csv, s_csv = self.w.file("mm.csv"), self.w.file("ms.csv")
        args = ["--clock", "realtime", "--duration", str(dur), "--domain", str(domain),
                "--quiet", "--rt-priority", "20"]
        slave = self.w.start("slave_node", ["--config", cfg, "--csv", s_csv, *args])
        master = self.w.start("master_node", ["--config", cfg, "--csv", m_csv, *args])
        self.assertEqual(master.wait(60), 0, master.stderr())
        self.assertEqual(slave.wait(60), 0, slave.stderr())
        m, s = columns(m_csv), columns(s_csv)
        self.assertEqual(len(m["t"]), dur * 1000)
        self.assertEqual(len(s["t"]), dur * 1000)
        after = [i for i, t in enumerate(m["t"]) if t >= 0.5]
        for rows, f, f_hat in ((m, "Fh", "Fh_hat"), (s, "Fe", "Fe_hat")):
            err = [rows[f_hat][i] - rows[f][i] for i in after]
            self.assertLess(math.sqrt(sum(e * e for e in err) / len(err)), 2.0, f)
        self.assertGreater(max(s["Fe"]), 1.0)  # the slave met the wall (from 2.9 s on)
        for i in range(len(s["t"])):
            wall = 150.0 * (s["xs"][i] - 0.1) if s["xs"][i] > 0.1 else 0.0
            self.assertAlmostEqual(s["Fe"][i], wall, delta=1e-9)
            self.assertEqual(s["xs_ee_x"][i], s["xs"][i])

    def test_paper_behaviour_and_measured_delay(self):
        domain = free_domain()
        dur = 4
        m_csv, s_csv = self.w.file("m.csv"), self.w.file("s.csv")
        # SCHED_FIFO where permitted (a warning otherwise): this machine is shared and noisy.
        rt = ["--rt-priority", "20"]
        slave = self.w.start("slave_node", node_args(domain, "realtime", dur, s_csv, rt))
        master = self.w.start("master_node", node_args(domain, "realtime", dur, m_csv, rt))
        self.assertEqual(master.wait(60), 0, master.stderr())
        self.assertEqual(slave.wait(60), 0, slave.stderr())
        for p in (master, slave):
            assert_phases(self, p, realtime=True)
            # No recorder: no telemetry reader, so none written, and every tick counted so.
            self.assertRegex(p.stderr(), rf"published {dur * 1000} state, 0 telemetry "
                                         rf"\({dur * 1000} more with no reader, not written\)")
        m, s = columns(m_csv), columns(s_csv)
        self.assertEqual(len(m["t"]), dur * 1000)
        self.assertEqual(len(s["t"]), dur * 1000)
        # Estimates converge within 0.5 s (50 ms RMS of the force error, paper-mode ripple).
        after = [i for i, t in enumerate(m["t"]) if t >= 0.5]
        for F, Fh in (("Fh", "Fh_hat"),):
            err = [m[Fh][i] - m[F][i] for i in after]
            self.assertLess(math.sqrt(sum(e * e for e in err) / len(err)), 2.0)
        err = [s["Fe_hat"][i] - s["Fe"][i] for i in after]
        self.assertLess(math.sqrt(sum(e * e for e in err) / len(err)), 2.0)
        # The one-way delay at use, measured per tick on the shared host clock: the stamp of
        # the tick minus the sender's stamp on the peer sample it used. It must be the
        # configured 250 ms plus the link latency the node measured (transit) plus the wait
        # for the next tick after release (under one period).
        for p, rows in ((master, m), (slave, s)):
            text = p.stderr()
            found = re.search(r"transit p50 (\d+) us", text)
            self.assertIsNotNone(found, text)
            transit_ms = int(found.group(1)) / 1000.0
            delays = sorted((rows["stamp_ns"][i] - rows["peer_stamp_ns"][i]) / 1e6
                            for i in range(len(rows["t"])) if rows["peer_stamp_ns"][i] > 0)
            p50, p99 = delays[len(delays) // 2], delays[int(0.99 * (len(delays) - 1))]
            self.assertGreaterEqual(p50, 250.0 + transit_ms - 0.2, f"{p.name}: p50 {p50} ms")
            self.assertLessEqual(p50, 250.0 + transit_ms + 1.2, f"{p.name}: p50 {p50} ms")
            # The tail is the machine's (host stalls of several ms are seen on these shared VMs):
            # bound it by the watchdog time, past which the node would have gone safe.
            self.assertLess(p99, 250.0 + 50.0, f"{p.name}: p99 {p99} ms")
        # Tracking: the slave follows the master delayed by the ticks it actually used, as well
        # as in the in-process run (within 2 mm RMS).
        sim = columns(run_sim(self.w, dur))
        lag = sorted(s["tick"][i] - s["peer_seq"][i] for i in range(1000, dur * 1000))
        d = int(lag[len(lag) // 2])
        # Tick counters agree within the start offset (one latency, under a period).
        self.assertIn(d, (249, 250, 251))

        def tracking_rms(mm, ss, k):
            free = [i for i in range(1000, dur * 1000) if ss["Fe"][i] == 0.0]
            return math.sqrt(sum((ss["xs"][i] - mm["xm"][i - k]) ** 2 for i in free) / len(free))

        rt, ref = tracking_rms(m, s, d), tracking_rms(sim, sim, 250)
        self.assertLess(rt, ref + 2e-3, f"real time {rt} m, in-process {ref} m")
        self.assertLess(rt, 5e-3)

    def test_missing_peer_times_out_with_a_clear_error(self):
        master = self.w.start("master_node", node_args(free_domain(), "realtime", 5,
                                                       peer_timeout=1.5))
        t0 = time.monotonic()
        self.assertEqual(master.wait(20), 1)
        self.assertLess(time.monotonic() - t0, 10)
        lines = [l for l in master.stderr().splitlines() if "no slave_node" in l]
        self.assertEqual(len(lines), 1, master.stderr())
        self.assertIn("DDS domain", lines[0])

    def test_sigint_mid_run_exits_cleanly_with_a_summary(self):
        before = nodes.shm_files()
        domain = free_domain()
        slave = self.w.start("slave_node", node_args(domain, "realtime", 60))
        master = self.w.start("master_node", node_args(domain, "realtime", 60))
        time.sleep(3.0)
        for p in (master, slave):
            p.signal(signal.SIGINT)
        for p in (master, slave):
            self.assertEqual(p.wait(15), 0, p.stderr())
            self.assertIn("stopped by signal", p.stderr())
            self.assertRegex(p.stderr(), r"link: \d+ samples received")
        self.assertEqual(nodes.shm_files() - before, set())

    def test_a_stalled_io_thread_ends_the_run_with_a_clear_error(self):
        # The master's --csv is a pipe that is held open and never read: once its buffer is
        # full the I/O thread blocks in a write that never returns, as a writer deadlocked in
        # the middleware does (docs/safety.md). The master must not run on blind and silent,
        # nor hang at the end: it ends the run within kIoStallNs (2 s), says why in one line,
        # and leaves with exit 1 once its I/O thread has had kIoFinishGrace (5 s); the slave,
        # hearing nothing, holds position in safe mode.
        before = nodes.shm_files()
        fifo = self.w.file("stalled.csv")
        os.mkfifo(fifo)
        read_end = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
        try:
            domain = free_domain()
            slave = self.w.start("slave_node", node_args(domain, "realtime", 60))
            master = self.w.start("master_node", node_args(domain, "realtime", 60, fifo))
            t0 = time.monotonic()
            self.assertEqual(master.wait(40), 1, master.stderr())
            self.assertLess(time.monotonic() - t0, 25, master.stderr())
            lines = [x for x in master.stderr().splitlines() if "made no progress" in x]
            self.assertEqual(len(lines), 1, master.stderr())
            self.assertRegex(lines[0], r"^master_node: tick \d+: the I/O thread .* made no "
                                       r"progress for 2 s: .*; the run ended$")
            self.assertIn("master_node: aborted after", master.stderr())
            nodes.wait_for_line(slave, r"safe mode \(link lost\): holding position", 10)
            slave.signal(signal.SIGINT)
            self.assertEqual(slave.wait(15), 0, slave.stderr())
        finally:
            os.close(read_end)
        self.assertEqual(nodes.shm_files() - before, set())

    def test_a_node_frozen_as_a_whole_is_not_taken_for_a_stalled_one(self):
        # The stall is timed while the loop runs: a master frozen (SIGSTOP) for longer than
        # kIoStallNs with its I/O thread runs on when thawed (through the burst of late ticks it
        # then runs before its I/O thread is scheduled), and finishes its run (exit 0) after the
        # link-loss fault the freeze is.
        domain = free_domain()
        slave = self.w.start("slave_node", node_args(domain, "realtime", 6))
        master = self.w.start("master_node", node_args(domain, "realtime", 6))
        time.sleep(2.0)
        master.signal(signal.SIGSTOP)
        time.sleep(2.5)
        master.signal(signal.SIGCONT)
        for p in (master, slave):
            self.assertEqual(p.wait(30), 0, p.stderr())
        self.assertNotIn("made no progress", master.stderr())
        self.assertIn("master_node: finished after 6000 ticks", master.stderr())


class BadInput(unittest.TestCase):
    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def test_bad_input_gives_one_line_and_exit_2(self):
        bad_xml = self.w.file("bad.xml")
        with open(bad_xml, "w") as f:
            f.write("<dds><profiles><participant profile_name='x'><rtps><nonsense/>")
        cases = {
            "missing config": (["--config", self.w.file("none.yaml")], "cannot open"),
            "bad clock": (["--config", PAPER, "--clock", "sundial"], "--clock"),
            "bad key": (["--config", PAPER, "--set", "slave.plant.mass_kg=0"],
                        "slave.plant.mass_kg"),
            "missing profile": (["--config", PAPER, "--dds-profile", self.w.file("no.xml")],
                                "no.xml"),
            "invalid profile": (["--config", PAPER, "--dds-profile", bad_xml], "bad.xml"),
            "unknown participant profile": (["--config", PAPER, "--participant-profile", "zz"],
                                            "zz"),
        }
        for name, (args, word) in cases.items():
            with self.subTest(name):
                p = self.w.start("master_node", args + ["--domain", str(free_domain())])
                self.assertEqual(p.wait(20), 2, p.stderr())
                lines = p.stderr().strip().splitlines()
                self.assertEqual(len(lines), 1, p.stderr())
                self.assertIn(word, lines[0])


if __name__ == "__main__":
    nodes.main()
