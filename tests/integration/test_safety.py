#!/usr/bin/python3
"""Fault injection with real processes: a killed peer puts the survivor into its safe mode
within the watchdog time plus one tick, with no force spike (master) and the slave holding its
position. Usage: test_safety.py --bin-dir BUILD_DIR [unittest args]
"""
import argparse
import os
import signal
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nodes  # noqa: E402
from nodes import Workdir, columns, free_domain, node_args  # noqa: E402

SAFE = 3
WATCHDOG_TICKS = 50  # safety.watchdog_s default 0.05 s at 1 ms


def first_safe_and_last_fresh(rows):
    """(tick the node entered SAFE, tick of the last fresh peer sample before it)."""
    safe = next(i for i, m in enumerate(rows["mode"]) if m == SAFE)
    seq = rows["peer_seq"]
    last_fresh = max(i for i in range(1, safe) if seq[i] != seq[i - 1])
    return safe, last_fresh


class KilledPeer(unittest.TestCase):
    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def run_and_kill(self, victim):
        domain = free_domain()
        rt = ["--rt-priority", "20"]
        m_csv, s_csv = self.w.file("m.csv"), self.w.file("s.csv")
        slave = self.w.start("slave_node", node_args(domain, "realtime", 6, s_csv, rt))
        master = self.w.start("master_node", node_args(domain, "realtime", 6, m_csv, rt))
        time.sleep(3.5)
        (slave if victim == "slave" else master).signal(signal.SIGKILL)
        survivor = master if victim == "slave" else slave
        self.assertEqual(survivor.wait(60), 0, survivor.stderr())
        self.assertRegex(survivor.stderr(), r"safety: 1 fault\(s\), last: link lost")
        return columns(m_csv if victim == "slave" else s_csv)

    def test_killed_slave_master_goes_safe_without_a_force_spike(self):
        m = self.run_and_kill("slave")
        safe, fresh = first_safe_and_last_fresh(m)
        # The watchdog fires within its time plus one tick of the last sample used.
        self.assertLessEqual(safe - fresh, WATCHDOG_TICKS + 1)
        self.assertGreaterEqual(safe - fresh, WATCHDOG_TICKS - 1)
        self.assertTrue(all(x == SAFE for x in m["mode"][safe:]))
        # The reflected force fades out: the engagement falls by at most one fade step per tick.
        e = m["engagement"]
        self.assertTrue(all(e[i] - e[i + 1] <= 0.001 / 0.2 + 1e-6 for i in range(safe, len(e) - 1)))
        self.assertEqual(e[-1], 0.0)
        # No spike: the command's tick-to-tick change after the fault stays within what it was
        # before (the paper-mode ripple), and its size within its range before.
        du = [abs(m["um"][i + 1] - m["um"][i]) for i in range(len(m["um"]) - 1)]
        before = max(du[safe - 2000:safe - 100])
        after = max(du[safe:safe + 1000])
        self.assertLessEqual(after, 1.5 * before, f"du before {before}, after {after}")
        self.assertLessEqual(max(abs(u) for u in m["um"][safe:]),
                             max(abs(u) for u in m["um"][safe - 3000:safe]) + 5.0)

    def test_killed_master_slave_holds_its_position(self):
        s = self.run_and_kill("master")
        safe, _ = first_safe_and_last_fresh(s)
        x_at_fault = s["xs"][safe]
        # Reference frozen with zero velocity: the slave stops where it is. Bound: until the
        # watchdog fires (50 ms) it still follows the last velocity it was given, then brakes;
        # at the paper's speeds (0.1-0.2 m/s) that is under 2.5 cm.
        drift = max(abs(x - x_at_fault) for x in s["xs"][safe:])
        self.assertLess(drift, 0.025, f"slave moved {drift} m after the master died")
        # And it is at rest by the end: the last second spans under 2 mm (the boundary layer
        # and the paper-mode velocity ripple keep a small chatter).
        last = s["xs"][-1000:]
        self.assertLess(max(last) - min(last), 2e-3)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin-dir", required=True)
    args, rest = parser.parse_known_args()
    b = os.path.abspath(args.bin_dir)
    nodes.BIN.update({"master_node": os.path.join(b, "master_node", "master_node"),
                      "slave_node": os.path.join(b, "slave_node", "slave_node")})
    unittest.main(argv=[sys.argv[0], *rest])
