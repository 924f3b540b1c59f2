#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Stiff contact (docs/stiff_contact.md), teleop_sim as a real subprocess on
config/stiff_wall.yaml with only the wall's stiffness and the delays changed by --set:

- every cell with stiffness in {1, 5, 20} kN/m and delay in {0.01, 0.05, 0.25} s meets the
  bounds scripts/contact_metrics.py --check applies (one contact per press, out of contact
  <= 2 %, no gap over 20 ms, first impact <= 1.2 x the elastic bound, sustained force <= 1.5 x
  its 200 ms average, free-motion tracking <= 3 mm RMS; at 0.01 and 0.05 s the rendered force
  within 25 % RMS of the true force one delay earlier);
- config/stiff_wall_wan.yaml (a delay varying 20-200 ms, jitter, 5 % bursty loss), and the
  20 kN/m cells over the varying trace and over the bursty loss alone, meet the same bounds
  (but the rendered force's, which is stated for constant delays);
- the channel's energy never falls below -1 mJ in those cells (the passivity layer with the
  energy tank, config/stiff_wall.yaml's); without the layer, or with its controllers but not
  the tank, it does, or the slave is held off the wall;
- each mechanism of the contact law, removed on its own, breaks the 20 kN/m cell: the paper's
  scheme, the contact damper at 0, the impedance on the observer's lagging F^_e.

Usage: test_stiff_contact.py --binary path/to/teleop_sim [unittest args]
"""
import argparse
import os
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import contact_metrics  # noqa: E402

CONFIG = os.path.join(ROOT, "config", "stiff_wall.yaml")
WALL_M = 0.1
SLAVE_KG = 5.0
BINARY = None
VARYING = "link.delay_trace=links/wan_varying.csv"
# The passivity layer off (the config's own has the controllers and the tank on).
NO_LAYER = ("passivity.controller=false", "passivity.tank=false")
ENERGY_J = 0.001  # the channel's energy never below -1 mJ
LOSSY = ("link.loss={model: gilbert_elliott, p_good_to_bad: 0.01, p_bad_to_good: 0.19, "
         "loss_good: 0, loss_bad: 1}")


def run_cell(directory, stiffness, delay_s, *extra):
    return contact_metrics.run_cell(BINARY, CONFIG, directory, stiffness, delay_s, extra,
                                    WALL_M, SLAVE_KG)


class StiffContact(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def test_every_stiff_cell_meets_the_bounds(self):
        for stiffness in (1000, 5000, 20000):
            for delay_s in (0.01, 0.05, 0.25):
                with self.subTest(stiffness=stiffness, delay_s=delay_s):
                    m = run_cell(self.tmp.name, stiffness, delay_s)
                    self.assertEqual(len(m["presses"]), 2, "the config presses twice")
                    bound = 0.25 if delay_s <= 0.05 else None
                    self.assertEqual(contact_metrics.violations(m, bound, ENERGY_J), [])
                    for p in m["presses"]:
                        self.assertEqual(p["contacts"], 1)
                        if bound is not None:
                            self.assertIsNotNone(p["reflection_error"])
                    # A scheme stable by feeling nothing is not done: the slave presses with
                    # the spring to the delayed master, several newtons.
                    self.assertGreater(min(p["press_force_N"] for p in m["presses"]), 4.0)

    def test_the_wide_area_config_meets_the_bounds(self):
        # config/stiff_wall_wan.yaml: 20-200 ms each way, 1 ms jitter, 5 % bursty loss. The
        # rendered-force bound is for constant 10 and 50 ms delays; the rest apply.
        wan = os.path.join(ROOT, "config", "stiff_wall_wan.yaml")
        m = contact_metrics.run_cell(BINARY, wan, self.tmp.name, 20000, 0.02, (), WALL_M,
                                     SLAVE_KG)
        self.assertEqual(len(m["presses"]), 2)
        self.assertEqual(contact_metrics.violations(m, None, ENERGY_J), [])
        # The same cells with the varying trace and the bursty loss on the stiff_wall base
        # delays (the benchmark's "varying" and "lossy" links).
        for link in (VARYING, LOSSY):
            for delay_s in (0.01, 0.05, 0.25):
                with self.subTest(link=link, delay_s=delay_s):
                    m = run_cell(self.tmp.name, 20000, delay_s, link)
                    self.assertEqual(contact_metrics.violations(m, None, ENERGY_J), [])

    def test_the_passivity_controller_keeps_the_slave_port_from_generating_energy(self):
        # The slave port's observer: without the controller the channel delivers more to the
        # wall than the master put in (the reference keeps pressing before the master has felt
        # anything); the admittance controller holds the reference back to the margin.
        off = run_cell(self.tmp.name, 20000, 0.01, *NO_LAYER)
        on = run_cell(self.tmp.name, 20000, 0.01, "passivity.controller=true", "passivity.tank=false")
        self.assertLess(off["least_energy_slave_J"], -0.1)
        self.assertGreaterEqual(on["least_energy_slave_J"], -0.001)
        # The master port's impedance controller at least halves its deficit (53 -> 15 mJ: its
        # damper is bounded, so it cannot cancel a slowly moving master's output entirely).
        self.assertLess(off["least_energy_master_J"], -0.02)
        self.assertGreater(on["least_energy_master_J"], 0.5 * off["least_energy_master_J"])

    def test_without_the_tank_the_channel_generates_energy_or_feels_nothing(self):
        # The contact law without the layer: the touch and the delayed spring generate
        # energy. With the controllers but not the tank: the master port's bounded damper
        # leaves a deficit at 10 ms, and at 250 ms the slave port holds the slave off the
        # wall (the operator, already deep inside, never pays for the press): no press at all.
        bare = run_cell(self.tmp.name, 20000, 0.01, *NO_LAYER)
        self.assertLess(bare["channel_energy_J"], -0.1)
        controllers = ("passivity.controller=true", "passivity.tank=false")
        short = run_cell(self.tmp.name, 20000, 0.01, *controllers)
        self.assertLess(short["channel_energy_J"], -ENERGY_J)
        long = run_cell(self.tmp.name, 20000, 0.25, *controllers)
        self.assertIn("no press (the delayed master never held 10 mm inside the wall)",
                      contact_metrics.violations(long, None))
        # With the tank: passive, and the slave presses with several newtons (above).
        tank = run_cell(self.tmp.name, 20000, 0.25)
        self.assertGreaterEqual(tank["channel_energy_J"], -ENERGY_J)
        self.assertGreater(min(p["press_force_N"] for p in tank["presses"]), 4.0)

    def test_the_papers_scheme_bounces_on_the_same_wall(self):
        m = run_cell(self.tmp.name, 20000, 0.25, "scheme=paper", *NO_LAYER)
        self.assertGreater(max(p["contacts"] for p in m["presses"]), 1)
        self.assertGreater(max(p["out_of_contact"] for p in m["presses"]), 0.02)

    def test_without_the_contact_damper_the_slave_bounces(self):
        m = run_cell(self.tmp.name, 20000, 0.25, "slave.contact.damping_Ns_per_m=0")
        self.assertTrue(any(p["contacts"] > 1 or p["out_of_contact"] > 0.02
                            for p in m["presses"]), m["presses"])

    def test_on_the_lagging_estimate_the_contact_chatters(self):
        m = run_cell(self.tmp.name, 20000, 0.25, "slave.contact.equivalent_force=false")
        self.assertGreater(m["chatter_N_per_s"], 2 * run_cell(self.tmp.name, 20000, 0.25)[
            "chatter_N_per_s"])


class WaveVariables(unittest.TestCase):
    """scheme wave (core::WavePort): the channel itself passive. Its energy, both ports' inputs
    less both ports' outputs as the passivity observers see them (W_m + W_s), stays above -1 mJ
    in every constant-delay cell from the paper's wall to 20 kN/m, where the paper's scheme and
    the contact law's channel generate joules; what the waves do not fix is the slave's own
    contact (it still bounces off the stiff walls: the contact law's job)."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def cell(self, stiffness, delay_s, scheme="wave"):
        return contact_metrics.run_cell(BINARY, CONFIG, self.tmp.name, stiffness, delay_s,
                                        (f"scheme={scheme}", *NO_LAYER), WALL_M, SLAVE_KG,
                                        against_master=scheme == "wave")

    def test_the_waves_keep_the_channel_passive(self):
        for stiffness in (150, 5000, 20000):
            for delay_s in (0.01, 0.05, 0.25):
                with self.subTest(stiffness=stiffness, delay_s=delay_s):
                    m = self.cell(stiffness, delay_s)
                    self.assertGreaterEqual(m["channel_energy_J"], -0.001)
                    # The hand presses twice; a master that feels the slave bounce may dip out
                    # of the wall and back in between (more presses of the delayed master).
                    self.assertGreaterEqual(len(m["presses"]), 2)
                    self.assertTrue(any(p["touched"] for p in m["presses"]))
                    # The per-port observer alone is no measure of the wave channel: a port
                    # also gets back (reflected) energy that it put in itself.
                    self.assertLessEqual(m["least_energy_J"], m["channel_energy_J"] + 1e-9)

    def test_the_other_schemes_channels_generate_energy_on_the_same_walls(self):
        for scheme in ("paper", "contact"):
            with self.subTest(scheme=scheme):
                self.assertLess(self.cell(20000, 0.25, scheme)["channel_energy_J"], -0.5)


class WaveContact(unittest.TestCase):
    """scheme wave_contact: the contact law behind the wave channel, the slave port's force the
    coupling the law has at each tick (SlidingModeController::referenceCoupling). On every
    constant-delay wall from 1 to 20 kN/m the channel stays passive (>= -1 mJ) and each press is
    one contact; the price is the waves' transparency (tracking and the rendered force, in
    docs/stiff_contact.md), which these tests do not claim."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def cell(self, stiffness, delay_s, *extra, scheme="wave_contact"):
        return contact_metrics.run_cell(BINARY, CONFIG, self.tmp.name, stiffness, delay_s,
                                        (f"scheme={scheme}", *NO_LAYER, *extra), WALL_M,
                                        SLAVE_KG, against_master=True)

    def test_the_slave_rests_on_the_wall_and_the_channel_stays_passive(self):
        for stiffness in (1000, 5000, 20000):
            for delay_s in (0.01, 0.05, 0.25):
                with self.subTest(stiffness=stiffness, delay_s=delay_s):
                    m = self.cell(stiffness, delay_s)
                    self.assertGreaterEqual(m["channel_energy_J"], -0.001)
                    self.assertEqual(len(m["presses"]), 2)
                    for p in m["presses"]:
                        self.assertEqual(p["contacts"], 1)
                        self.assertLessEqual(p["impact_ratio"], 1.2)
                        self.assertLessEqual(p["sustained_ratio"], 1.5)
                        # At 250 ms the wave's reference reaches the wall ~0.1 s after the
                        # delayed master (its lag): the press starts with that gap.
                        if delay_s <= 0.05:
                            self.assertLessEqual(p["out_of_contact"], 0.02)
                        self.assertGreater(p["press_force_N"], 4.0)

    def test_without_the_contact_law_the_waves_bounce(self):
        m = self.cell(20000, 0.01, scheme="wave")
        self.assertGreater(max(p["contacts"] for p in m["presses"]), 1)

    def test_the_drift_correction_costs_the_channel_its_passivity(self):
        # Why wave_contact's wave.drift_rad_per_s defaults to 0 (wave's 0.2).
        m = self.cell(20000, 0.05, "wave.drift_rad_per_s=0.2")
        self.assertLess(m["channel_energy_J"], -0.001)
        self.assertGreaterEqual(self.cell(20000, 0.05)["channel_energy_J"], -0.001)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--binary", required=True)
    args, rest = parser.parse_known_args()
    BINARY = os.path.abspath(args.binary)
    unittest.main(argv=[sys.argv[0], *rest])
