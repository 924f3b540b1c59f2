#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""teleop_sim run as a real subprocess: the CSV contract, determinism, warnings, bad input,
N axes, and the plotting/metrics scripts on its output.

Usage: test_teleop_sim.py --binary path/to/teleop_sim [unittest args]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PAPER = os.path.join(ROOT, "config", "paper.yaml")
PRINTED = os.path.join(ROOT, "config", "paper_as_printed.yaml")
PY = "/usr/bin/python3"
BINARY = None

COLUMNS = ["t", "xm", "xm_hat", "vm", "vm_hat", "xs", "xs_hat", "vs", "vs_hat", "Fh", "Fh_hat",
           "Fe", "Fe_hat", "um", "us", "s_hat", "Fe_rendered", "xm_d", "W_m",
           "W_s"]


def run(*args, timeout=120):
    return subprocess.run([BINARY, *args], capture_output=True, text=True, timeout=timeout)


class TeleopSim(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.dir, name)

    def test_csv_has_exactly_the_contract_columns_and_one_row_per_tick(self):
        out = self.path("a.csv")
        r = run("--config", PAPER, "--duration", "2", "--csv", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out) as f:
            lines = f.read().splitlines()
        self.assertEqual(lines[0].split(","), COLUMNS)
        self.assertEqual(len(lines) - 1, 2000)
        t = [float(line.split(",")[0]) for line in lines[1:]]
        self.assertEqual(t[0], 0.0)
        self.assertAlmostEqual(t[-1], 1.999, places=9)
        self.assertIn("t =", r.stderr)  # progress on stderr
        self.assertEqual(r.stdout, "")

    def test_two_runs_are_byte_identical(self):
        a, b = self.path("a.csv"), self.path("b.csv")
        for out in (a, b):
            self.assertEqual(run("--config", PAPER, "--duration", "1", "--csv", out,
                                 "--quiet").returncode, 0)
        with open(a, "rb") as fa, open(b, "rb") as fb:
            self.assertEqual(fa.read(), fb.read())

    def test_printed_config_warns_about_the_relay(self):
        r = run("--config", PRINTED, "--duration", "0.5", "--csv", self.path("p.csv"), "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("warning:", r.stderr)
        self.assertIn("relay", r.stderr)

    def test_set_override_changes_the_run(self):
        a, b = self.path("a.csv"), self.path("b.csv")
        run("--config", PAPER, "--duration", "1", "--csv", a, "--quiet")
        r = run("--config", PAPER, "--duration", "1", "--csv", b, "--quiet",
                "--set", "master.observer.mode=improved")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(a) as fa, open(b) as fb:
            self.assertNotEqual(fa.read(), fb.read())

    def test_three_axes_get_suffixed_columns(self):
        out = self.path("n.csv")
        r = run("--config", PAPER, "--duration", "0.2", "--csv", out, "--quiet",
                "--set", "axes=3", "--set", "master.plant.mass_kg=[5, 4, 3]")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out) as f:
            header = f.readline().strip().split(",")
        expected = ["t"] + [f"{c}_{i}" for i in range(3) for c in COLUMNS[1:]]
        self.assertEqual(header, expected)

    def test_bad_input_gives_one_line_and_exit_2(self):
        cases = {
            "missing config": ["--csv", self.path("x.csv")],
            "no such file": ["--config", self.path("nope.yaml"), "--csv", self.path("x.csv")],
            "unknown key": ["--config", PAPER, "--csv", self.path("x.csv"),
                            "--set", "master.plant.colour=red"],
            "bad value": ["--config", PAPER, "--csv", self.path("x.csv"),
                          "--set", "master.plant.mass_kg=-1"],
            "malformed set": ["--config", PAPER, "--csv", self.path("x.csv"), "--set", "axes"],
            "bad duration": ["--config", PAPER, "--csv", self.path("x.csv"), "--duration", "-3"],
            "unwritable csv": ["--config", PAPER, "--csv", self.path("no/such/dir/x.csv")],
            "unknown flag": ["--config", PAPER, "--csv", self.path("x.csv"), "--frobnicate"],
        }
        expected_words = {
            "no such file": "cannot open", "unknown key": "master.plant.colour",
            "bad value": "master.plant.mass_kg", "malformed set": "key.path=value",
            "bad duration": "--duration", "unwritable csv": "x.csv",
        }
        for name, args in cases.items():
            with self.subTest(name):
                r = run(*args)
                self.assertEqual(r.returncode, 2, f"{name}: {r.stderr}")
                lines = r.stderr.strip().splitlines()
                self.assertEqual(len(lines), 1, f"{name}: {r.stderr!r}")
                if name in expected_words:
                    self.assertIn(expected_words[name], lines[0])

    def test_plot_and_metrics_on_a_real_run(self):
        out = self.path("run.csv")
        r = run("--config", PAPER, "--duration", "6", "--csv", out, "--quiet",
                "--set", "master.observer.mode=improved", "--set", "slave.observer.mode=improved")
        self.assertEqual(r.returncode, 0, r.stderr)
        p = subprocess.run([PY, os.path.join(ROOT, "scripts", "plot.py"), out,
                            "--out-dir", self.path("fig")], capture_output=True, text=True,
                           timeout=120)
        self.assertEqual(p.returncode, 0, p.stderr)
        for name in ("fig1_positions.png", "fig2_environment_force.png", "fig3_human_force.png"):
            with open(self.path(os.path.join("fig", name)), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        m = subprocess.run([PY, os.path.join(ROOT, "scripts", "metrics.py"), out],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(m.returncode, 0, m.stderr)
        axis = json.loads(m.stdout)["axes"][0]
        self.assertLess(axis["fh_convergence_s"], 0.5)
        self.assertLess(axis["fe_convergence_s"], 0.5)
        self.assertEqual(len(axis["contact_intervals_s"]), 1)  # the first contact, ~2.9-5.1 s
        self.assertGreater(axis["max_penetration_m"], 0.01)

    def test_task_space_plots_and_metrics_on_a_real_run(self):
        # config/desk_to_arm6.yaml (MuJoCo): the task-space columns, plot_task_space.py's three
        # figures and task_space_metrics.py's measures and checks, with the run's own config.
        cfg = os.path.join(ROOT, "config", "desk_to_arm6.yaml")
        out = self.path("task.csv")
        r = run("--config", cfg, "--csv", out, "--quiet")
        if "needs a build with MuJoCo" in r.stderr:
            self.skipTest("built without MuJoCo")
        self.assertEqual(r.returncode, 0, r.stderr)
        p = subprocess.run([PY, os.path.join(ROOT, "scripts", "plot_task_space.py"), out,
                            "--out-dir", self.path("task"), "--config", cfg],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(p.returncode, 0, p.stderr)
        for name in ("task_paths.png", "task_force.png", "task_tracking.png"):
            with open(self.path(os.path.join("task", name)), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        metrics = os.path.join(ROOT, "scripts", "task_space_metrics.py")
        m = subprocess.run([PY, metrics, out, "--config", cfg, "--check", "--json",
                            self.path("m.json")], capture_output=True, text=True, timeout=120)
        self.assertEqual(m.returncode, 0, m.stdout + m.stderr)
        with open(self.path("m.json")) as f:
            j = json.load(f)
        self.assertLess(j["tracking_rms_m"], 0.002)
        self.assertEqual(len(j["clutches"]), 1)
        self.assertEqual(len(j["presses"]), 1)
        # --check fails, naming the bound, when a bound is missed: a box the tool leaves.
        m = subprocess.run([PY, metrics, out, "--config", cfg, "--check", "--set",
                            "task_space.mapping.workspace.max_m=[0.7, 0.01, 0.1]"],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(m.returncode, 1, m.stdout + m.stderr)
        self.assertIn("the tool left its box", m.stderr)
        # Bad input: one line, exit 2.
        for args, problem in (([self.path("nope.csv"), "--config", cfg], "nope.csv"),
                              ([out], "give --config or --force-scale"),
                              ([PRINTED.replace("paper_as_printed.yaml", "paper.yaml"), "--config",
                                cfg], "not a task-space run")):
            m = subprocess.run([PY, metrics, *args], capture_output=True, text=True, timeout=60)
            self.assertEqual(m.returncode, 2, m.stderr)
            self.assertIn(problem, m.stderr)
            self.assertEqual(len(m.stderr.strip().splitlines()), 1, m.stderr)
        p = subprocess.run([PY, os.path.join(ROOT, "scripts", "plot_task_space.py"), out,
                            "--out-dir", self.path("x"), "--config", PAPER],
                           capture_output=True, text=True, timeout=60)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("not a task-space config", p.stderr)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--binary", required=True)
    args, rest = parser.parse_known_args()
    BINARY = os.path.abspath(args.binary)
    unittest.main(argv=[sys.argv[0], *rest])
