#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Stiff contact over a wide-area link, for real: config/stiff_wall_wan.yaml (a 20 kN/m wall,
scheme: contact, a delay varying 20-200 ms each way, 1 ms jitter, 5 % bursty loss) run as a
real-time master_node and slave_node pair over Fast DDS on loopback.

Checks, on the merged CSV of the two nodes (scripts/merge_node_csv.py), the bounds of
scripts/contact_metrics.py --check: one contact per press, out of contact <= 2 %, no gap over
20 ms, first impact <= 1.2 x the elastic bound, sustained force <= 1.5 x its 200 ms average,
free-motion tracking <= 3 mm RMS (the rendered-force bound is stated for constant 10 and 50 ms
delays only). And that the network was what the config says: each node dropped 5 % +- 1.5 % of
its samples on purpose (about 120 bursts of 5 in a run, 2.5 sigma; the seed is fixed, so the
draws repeat from run to run), with the median delay at
use the constant 20 ms plus the trace's median for that direction over the run (within 10 ms).

Usage: test_stiff_contact_rt.py --bin-dir BUILD_DIR [--part all|alone|shared] [unittest args]
"""
import os
import re
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nodes  # noqa: E402
from nodes import Workdir, free_domain, node_args  # noqa: E402

sys.path.insert(0, os.path.join(nodes.ROOT, "scripts"))
import contact_metrics  # noqa: E402

CONFIG = os.path.join(nodes.ROOT, "config", "stiff_wall_wan.yaml")
DURATION_S = 13


def trace_median_s(column):
    """The median over the run of one direction's extra delay in the config's trace."""
    values = []
    with open(os.path.join(nodes.ROOT, "config", "links", "wan_varying.csv")) as f:
        next(f)
        for line in f:
            row = [float(x) for x in line.split(",")]
            if row[0] <= DURATION_S:
                values.append(row[column])
    values.sort()
    return values[len(values) // 2]


class StiffContactOverAWan(unittest.TestCase):
    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def test_the_slave_rests_on_the_wall_over_a_varying_lossy_link(self):
        domain = free_domain()
        m_csv, s_csv = self.w.file("m.csv"), self.w.file("s.csv")
        rt = ["--rt-priority", "20"]
        slave = self.w.start("slave_node", node_args(domain, "realtime", DURATION_S, s_csv, rt,
                                                     config=CONFIG))
        master = self.w.start("master_node", node_args(domain, "realtime", DURATION_S, m_csv, rt,
                                                       config=CONFIG))
        for p in (slave, master):
            self.assertEqual(p.wait(90), 0, p.stderr())
        for name, err in (("master", master.stderr()), ("slave", slave.stderr())):
            self.assertIn("safety: 0 fault(s)", err)
            link = re.search(r"link: (\d+) samples received, (\d+) lost, .* \((\d+) of the lost "
                             r"dropped on purpose", err)
            self.assertTrue(link, err)
            received, dropped = int(link.group(1)), int(link.group(3))
            fraction = dropped / (received + dropped)
            self.assertGreaterEqual(fraction, 0.035, f"{name}: {fraction:.4f} dropped")
            self.assertLessEqual(fraction, 0.065, f"{name}: {fraction:.4f} dropped")
            delay = re.search(r"delay at use = configured 20\.000 ms \+ p50 (\d+) us", err)
            self.assertTrue(delay, err)
            # The extra delay is the trace's for the direction this node receives (the master
            # receives slave -> master), plus about half the jitter and the link's latency.
            want_s = trace_median_s(2 if name == "master" else 1)
            got_s = int(delay.group(1)) * 1e-6
            self.assertLess(abs(got_s - want_s), 0.01,
                            f"{name}: {delay.group(0)}, the trace's median {want_s:.4f} s")
        run = self.w.file("run.csv")
        merged = subprocess.run([sys.executable,
                                 os.path.join(nodes.ROOT, "scripts", "merge_node_csv.py"),
                                 m_csv, s_csv, "--out", run],
                                capture_output=True, text=True, timeout=120)
        self.assertEqual(merged.returncode, 0, merged.stderr)
        m = contact_metrics.metrics(contact_metrics.load(run), 0.1, 20000.0, 5.0, 0.1, 0.1)
        print(f"\nreal-time WAN pair: tracking {1000 * (m['tracking_rms_m'] or 0):.2f} mm, "
              + "; ".join(f"press {i + 1}: {p.get('contacts')} contact(s), "
                          f"{100 * p.get('out_of_contact', 1):.1f} % out, impact "
                          f"{p.get('impact_ratio', 0):.2f}, sustained {p.get('sustained_ratio', 0):.2f}"
                          for i, p in enumerate(m["presses"])), file=sys.stderr)
        self.assertEqual(len(m["presses"]), 2)
        # Every bound, the channel's energy (>= -1 mJ, the energy tank) included.
        self.assertEqual(contact_metrics.violations(m, None, 0.001), [])
        self.assertIsNotNone(m["channel_energy_J"])


if __name__ == "__main__":
    nodes.main()
