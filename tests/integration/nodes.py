# SPDX-License-Identifier: Apache-2.0
"""Helpers for the multi-process tests: start real master_node/slave_node/teleop_sim processes
on the loopback DDS profile, each test on its own DDS domain, and always end them by PID."""
import argparse
import csv
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PAPER = os.path.join(ROOT, "config", "paper.yaml")
BIN = {}  # name -> path, filled by the test runner from --bin-dir
# The sanitizers the binaries under test were built with ("" for none): tests/CMakeLists.txt sets
# TELEOP_SANITIZER on every test of a -fsanitize build (scripts/test.sh --sanitize). ASan runs
# the nodes 2-5x slower and holds freed memory in quarantine, so a real-time deadline or a
# memory bound of a plain build would fail for the sanitizer's sake: such bounds are scaled or
# skipped there, and say so.
SANITIZER = os.environ.get("TELEOP_SANITIZER", "")


def under_sanitizer(what):
    """True (and a note on stderr naming the check) when running under a sanitizer."""
    if SANITIZER:
        print(f"[{SANITIZER} build] {what}", file=sys.stderr)
    return bool(SANITIZER)


def free_domain():
    """A DDS domain unlikely to collide with a test running in parallel (0-232 are valid)."""
    return random.Random(os.getpid() * 7919 + time.time_ns()).randrange(20, 232)


class Proc:
    """A started process whose stderr goes to a file; killed by PID on close()."""

    def __init__(self, name, args, workdir):
        self.name = name
        self.err_path = os.path.join(workdir, f"{name}.{len(os.listdir(workdir))}.stderr")
        self.err = open(self.err_path, "w")
        self.p = subprocess.Popen([BIN[name], *args], stdout=subprocess.DEVNULL, stderr=self.err,
                                  stdin=subprocess.DEVNULL)

    @property
    def pid(self):
        return self.p.pid

    def wait(self, timeout):
        try:
            return self.p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            text = self.stderr()
            self.close()
            raise AssertionError(f"{self.name} did not finish within {timeout} s:\n{text}")

    def signal(self, sig):
        if self.p.poll() is None:
            os.kill(self.p.pid, sig)

    def stderr(self):
        self.err.flush()
        with open(self.err_path) as f:
            return f.read()

    def close(self):
        if self.p.poll() is None:
            os.kill(self.p.pid, signal.SIGKILL)
            self.p.wait(timeout=10)
        self.err.close()


def node_args(domain, clock, duration, csv_path=None, extra=(), peer_timeout=20, config=PAPER):
    args = ["--config", config, "--clock", clock, "--duration", str(duration), "--domain",
            str(domain), "--quiet", "--peer-timeout", str(peer_timeout)]
    if csv_path:
        args += ["--csv", csv_path]
    return args + list(extra)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def sim_mismatch(node_csv, sim_csv):
    """None if a node's CSV holds exactly teleop_sim's values: as many rows, and its contract
    columns (teleop_sim's, at least 8, before the node's own link columns) equal to teleop_sim's
    row for row; otherwise what differs, in one line."""
    sh, srows = read_csv(sim_csv)
    h, rows = read_csv(node_csv)
    name = os.path.basename(node_csv)
    shared = [c for c in h if c in sh]
    if len(rows) != len(srows):
        return f"{name}: {len(rows)} rows, teleop_sim {len(srows)}"
    if shared != h[:len(shared)] or len(shared) < 8:
        return f"{name}: contract columns {shared} are not teleop_sim's, first"
    idx = [sh.index(c) for c in shared]
    for k, (a, b) in enumerate(zip(rows, srows)):
        if [b[i] for i in idx] != a[:len(shared)]:
            return f"{name} differs from teleop_sim at row {k}: {a[:len(shared)]} != " \
                   f"{[b[i] for i in idx]}"
    return None


def columns(path):
    """{column name: list of floats}"""
    header, rows = read_csv(path)
    return {h: [float(r[i]) for r in rows] for i, h in enumerate(header)}


def shm_files():
    try:
        return {f for f in os.listdir("/dev/shm") if f.startswith(("fastrtps", "fast_datasharing",
                                                                    "sem.fastrtps"))}
    except FileNotFoundError:
        return set()


class Workdir:
    def __init__(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.path = self.tmp.name
        self.procs = []

    def start(self, name, args):
        p = Proc(name, args, self.path)
        self.procs.append(p)
        return p

    def file(self, name):
        return os.path.join(self.path, name)

    def cleanup(self):
        for p in self.procs:
            p.close()
        self.tmp.cleanup()


# Where each program the tests run lives in a build folder.
BUILD_PATHS = {
    "master_node": "master_node/master_node",
    "slave_node": "slave_node/slave_node",
    "teleop_sim": "tools/teleop_sim/teleop_sim",
    "teleop_record": "tools/teleop_record/teleop_record",
    "teleop_ctl": "tools/teleop_ctl/teleop_ctl",
    "dds_probe": "tests/dds_probe",
    "test_plugin": "tests/plugins/libteleop_test_plugin.so",
    "device_emulator": "examples/drivers/udp_device/device_emulator",
    "udp_plugin": "examples/drivers/udp_device/libteleop_udp_device.so",
}
PARTS = ("all", "alone", "shared")


def wait_for_line(proc, pattern, timeout, watch=()):
    """Waits until `pattern` appears in the process's stderr; fails if it, or one of the
    processes in `watch`, exits first."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if re.search(pattern, proc.stderr(), re.M):
            return
        for p in (proc, *watch):
            if p.p.poll() is not None:
                raise AssertionError(f"{p.name} exited ({p.p.returncode}) before {proc.name} "
                                     f"printed {pattern!r}:\n{p.stderr()}")
        time.sleep(0.02)
    raise AssertionError(f"{proc.name} did not print {pattern!r} within {timeout} s:\n"
                         f"{proc.stderr()}" + "".join(f"\n{p.name}:\n{p.stderr()}" for p in watch))


def shares_the_machine(why):
    """Marks a test method or class whose checks hold with other tests running beside it (a
    lock-step run is in simulated time; a probe's matching has seconds to spare), so that its
    ctest entry need not run alone (RUN_SERIAL). `why` says which. Everything unmarked runs
    alone: a real-time deadline or a per-tick bound needs a quiet machine."""
    def mark(obj):
        obj.shares_the_machine = why
        return obj
    return mark


class PartLoader(unittest.TestLoader):
    """Loads the tests of one part: "alone" (unmarked), "shared" (shares_the_machine) or all."""

    def __init__(self, part):
        super().__init__()
        self.part = part

    def getTestCaseNames(self, case):
        names = super().getTestCaseNames(case)
        if self.part == "all":
            return names
        shared = lambda n: bool(getattr(case, "shares_the_machine", None)  # noqa: E731
                                or getattr(getattr(case, n), "shares_the_machine", None))
        return [n for n in names if shared(n) == (self.part == "shared")]


def main(add_arguments=None, before_tests=None, verbosity=1):
    """The integration scripts' command line: --bin-dir BUILD_DIR (the programs under test),
    --part {all,alone,shared} (tests/CMakeLists.txt runs the "alone" part RUN_SERIAL), the
    script's own options (`add_arguments(parser)`, read by `before_tests(args)`), then
    unittest's. A part that selects no test is an error, so no ctest entry can pass empty."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin-dir", required=True)
    parser.add_argument("--part", choices=PARTS, default="all")
    if add_arguments:
        add_arguments(parser)
    args, rest = parser.parse_known_args()
    build = os.path.abspath(args.bin_dir)
    BIN.update({name: os.path.join(build, path) for name, path in BUILD_PATHS.items()})
    if before_tests:
        before_tests(args)
    program = unittest.main(argv=[sys.argv[0], *rest], testLoader=PartLoader(args.part),
                            verbosity=verbosity, exit=False)
    result = program.result
    if result.testsRun == 0:
        print(f"{os.path.basename(sys.argv[0])}: no test in part {args.part!r}",
              file=sys.stderr)
        sys.exit(1)
    sys.exit(0 if result.wasSuccessful() else 1)
