#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""teleop_record --serve (the live view, a Foxglove WebSocket server) with real master_node and
slave_node processes over Fast DDS on loopback, and Foxglove's own client library and decoder
(tests/liveview/client.mjs: @foxglove/ws-protocol, @foxglove/omgidl-serialization).

Usage: test_liveview.py --bin-dir BUILD_DIR [--part all|alone|shared] [unittest args].
Exit 77 (skipped) only when node or tests/liveview/node_modules is missing
(tests/liveview/install.sh installs them).

Every test runs on its own random DDS domain with the server on a free loopback port (--serve
127.0.0.1:0); every process is started here and ended by PID.
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nodes  # noqa: E402
from nodes import Workdir, free_domain, node_args, read_csv  # noqa: E402

CLIENT = os.path.join(nodes.ROOT, "tests", "liveview", "client.mjs")
LAYOUT = os.path.join(nodes.ROOT, "config", "foxglove", "teleop.json")
PER_TICK = ["teleop/master_state", "teleop/slave_state", "teleop/master_telemetry",
            "teleop/slave_telemetry"]
# Node CSV column -> Telemetry field (axis 0), per side.
FIELDS = {
    "master": {"xm": "true_position_m", "xm_hat": "position_hat_m", "vm": "true_velocity_m_per_s",
               "vm_hat": "velocity_hat_m_per_s", "Fh": "true_force_N", "Fh_hat": "force_hat_N",
               "um": "command_N"},
    "slave": {"xs": "true_position_m", "xs_hat": "position_hat_m", "vs": "true_velocity_m_per_s",
              "vs_hat": "velocity_hat_m_per_s", "Fe": "true_force_N", "Fe_hat": "force_hat_N",
              "us": "command_N", "s_hat": "sliding_variable"},
}


def client_missing():
    if shutil.which("node") is None:
        return "node is not installed"
    if not os.path.isdir(os.path.join(nodes.ROOT, "tests", "liveview", "node_modules", "ws")):
        return "tests/liveview/node_modules is missing (run tests/liveview/install.sh)"
    return None


def wait_for(proc, pattern, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = re.search(pattern, proc.stderr(), re.M)
        if found:
            return found
        if proc.p.poll() is not None:
            raise AssertionError(f"{proc.name} exited ({proc.p.returncode}):\n{proc.stderr()}")
        time.sleep(0.05)
    raise AssertionError(f"no /{pattern}/ from {proc.name} within {timeout} s:\n{proc.stderr()}")


def peak_rss_mb(pid):
    with open(f"/proc/{pid}/status") as f:
        return int(re.search(r"VmHWM:\s+(\d+) kB", f.read()).group(1)) / 1024


class Client:
    """node client.mjs MODE URL ..., stdout and stderr to files; killed by PID on close()."""

    def __init__(self, w, args):
        self.out_path = w.file(f"client.{len(os.listdir(w.path))}.out")
        self.out = open(self.out_path, "w")
        self.p = subprocess.Popen(["node", CLIENT, *args], stdout=self.out,
                                  stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)

    def text(self):
        self.out.flush()
        with open(self.out_path) as f:
            return f.read()

    def wait(self, timeout):
        try:
            rc = self.p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.close()
            raise AssertionError(f"client.mjs did not finish in {timeout} s:\n{self.text()}")
        return rc, self.text()

    def close(self):
        if self.p.poll() is None:
            os.kill(self.p.pid, signal.SIGKILL)
            self.p.wait(timeout=10)
        self.out.close()


class LiveView(unittest.TestCase):
    def setUp(self):
        self.w = Workdir()
        self.clients = []
        self.domain = free_domain()

    def tearDown(self):
        for c in self.clients:
            c.close()
        self.w.cleanup()

    def client(self, *args):
        c = Client(self.w, list(args))
        self.clients.append(c)
        return c

    def recorder(self, *extra):
        # Not --quiet: the live view's lines (clients connected, dropped) are what is checked.
        rec = self.w.start("teleop_record", ["--serve", "127.0.0.1:0", "--domain",
                                             str(self.domain), "--duration", "120", *extra])
        port = wait_for(rec, r"ws://127\.0\.0\.1:(\d+)", 30).group(1)
        wait_for(rec, r"ready:", 30)
        return rec, f"ws://127.0.0.1:{port}"

    def pair(self, duration, csv=(None, None), pair=None):
        """A real-time pair that waits for the recorder (so it records, and serves, from tick 0)."""
        extra = ["--wait-for-recorder"] + (["--pair", pair] if pair else [])
        slave = self.w.start("slave_node", node_args(self.domain, "realtime", duration, csv[1],
                                                     extra=extra))
        master = self.w.start("master_node", node_args(self.domain, "realtime", duration, csv[0],
                                                       extra=extra))
        return master, slave

    def finish(self, rec, master, slave, timeout=60, loss_ok=False):
        """Both nodes end well and the recorder lost nothing: a viewer that held up the
        recorder's writer thread would overflow its queues (LOSS, exit 1). `loss_ok`: samples
        the recorder never received (DDS, on a starved machine) are allowed, ones its own queues
        dropped are not."""
        for p in (master, slave):
            self.assertEqual(p.wait(timeout), 0, p.stderr())
        try:
            rc = rec.p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            # It stops by itself once it has both nodes' finished Status; on a loaded machine
            # that Status is sometimes not delivered before a node exits (not the live view's
            # doing): then stop it, and its loss check says "not checked" for that node.
            rec.signal(signal.SIGINT)
            rc = rec.wait(30)
        self.assertNotIn("dropped by full queues", rec.stderr())
        if loss_ok and rc == 1 and "loss check FAILED" in rec.stderr():
            print(f"live view: the recorder missed samples in DDS (load "
                  f"{os.getloadavg()[0]:.0f}); none dropped by its own queues", file=sys.stderr)
            return
        self.assertEqual(rc, 0, rec.stderr())
        self.assertNotIn("LOSS", rec.stderr())
        self.assertRegex(rec.stderr(), r"loss check (passed|not possible)")

    def test_payloads_decoded_by_foxglove_equal_the_node_csvs_tick_for_tick(self):
        rec, url = self.recorder("--serve-rate", "0", "--out", self.w.file("run.mcap"))
        out = self.w.file("watch.json")
        watch = self.client("watch", url, "--out", out, "--max-s", "60")
        time.sleep(0.5)  # connected: it subscribes to each channel as the pair appears
        csv = (self.w.file("master.csv"), self.w.file("slave.csv"))
        master, slave = self.pair(5, csv)
        self.finish(rec, master, slave)
        rc, text = watch.wait(30)  # the recorder's exit closes the connection
        self.assertEqual(rc, 0, text)
        with open(out) as f:
            got = json.load(f)
        self.assertEqual(got["serverInfo"]["capabilities"], ["time"])
        topics = {c["topic"]: c for c in got["channels"]}
        for t in PER_TICK + ["teleop/master_status", "teleop/slave_status"]:
            self.assertEqual((topics[t]["encoding"], topics[t]["schemaEncoding"]),
                             ("cdr", "omgidl"), t)
        self.assertGreater(got["times"], 10, "server time messages")
        self.assertTrue(any("full rate" in s["message"] for s in got["statuses"]),
                        got["statuses"])
        for side in ("master", "slave"):
            header, rows = read_csv(csv[0] if side == "master" else csv[1])
            by_tick = {int(r[header.index("tick")]): r for r in rows}
            msgs = got["messages"][f"teleop/{side}_telemetry"]
            seqs = [int(m["seq"]) for m in msgs]
            # Every tick from the first one served on, in order, none missing or repeated. A
            # viewer joins a run in progress: the channels are advertised when the pair
            # appears, and the ticks before the client's subscription arrives are not sent
            # (tens of ms here; up to a second on a loaded machine).
            self.assertEqual(seqs, list(range(seqs[0], seqs[0] + len(seqs))), side)
            self.assertLessEqual(seqs[0], 1000, side)
            self.assertEqual(seqs[-1], max(by_tick), side)
            for m in msgs:
                row = by_tick[int(m["seq"])]
                for col, field in FIELDS[side].items():
                    self.assertEqual(float(row[header.index(col)]), m[field][0],
                                     f"{side} tick {m['seq']} {col}")
                self.assertEqual(int(row[header.index("stamp_ns")]), int(m["stamp_ns"]))
            states = got["messages"][f"teleop/{side}_state"]
            self.assertEqual([int(s["seq"]) for s in states][-1], max(by_tick), side)
        # The layout (config/foxglove/teleop.json): every plotted path is a number in what the
        # viewer received, and its topic is in the recording too (the same layout opens both).
        with open(LAYOUT) as f:
            layout = json.load(f)
        info = subprocess.run([nodes.BIN["teleop_record"], "info", self.w.file("run.mcap")],
                              capture_output=True, text=True, timeout=60)
        self.assertEqual(info.returncode, 0, info.stderr)
        paths = [p["value"] for c in layout["configById"].values() for p in c["paths"]]
        self.assertEqual(len(paths), 9)  # Figs. 1-3 and the two ports' energies
        for p in paths:
            topic, field, index = re.fullmatch(r"([\w/]+)\.(\w+)\[(\d+)\]", p).groups()
            self.assertIsInstance(got["messages"][topic][-1][field][int(index)], float, p)
            self.assertRegex(info.stdout, rf"(?m)^  {re.escape(topic)}\s", p)
        print(f"live view: {len(got['messages']['teleop/master_telemetry'])} master and "
              f"{len(got['messages']['teleop/slave_telemetry'])} slave telemetry ticks equal "
              "the node CSVs", file=sys.stderr)

    @nodes.shares_the_machine("lock-step runs in simulated time")
    def test_a_task_space_pair_serves_both_tools_as_frame_transforms(self):
        # config/desk_to_arm6.yaml: the recorder derives foxglove.FrameTransforms (JSON) from
        # each node's telemetry; Foxglove's client receives them beside the CDR channels, each
        # the pose of a telemetry sample received at the same time (lock-step's batches share
        # a receive time; the feed may drop some of either under lock-step's burst, and counts
        # them).
        cfg = os.path.join(nodes.ROOT, "config", "desk_to_arm6.yaml")
        rec, url = self.recorder("--serve-rate", "0")
        out = self.w.file("watch.json")
        watch = self.client("watch", url, "--out", out, "--max-s", "60")
        time.sleep(0.5)
        wait = ["--wait-for-recorder"]
        slave = self.w.start("slave_node", node_args(self.domain, "lockstep", 1, None, wait,
                                                     config=cfg))
        master = self.w.start("master_node", node_args(self.domain, "lockstep", 1, None, wait,
                                                       config=cfg))
        self.finish(rec, master, slave)
        rc, text = watch.wait(30)
        self.assertEqual(rc, 0, text)
        with open(out) as f:
            got = json.load(f)
        kinds = {c["topic"]: (c["encoding"], c["schemaName"]) for c in got["channels"]}
        for side in ("master", "slave"):
            topic = f"teleop/{side}_tool_frames"
            self.assertEqual(kinds[topic], ("json", "foxglove.FrameTransforms"))
            frames, telemetry = got["messages"][topic], got["messages"][f"teleop/{side}_telemetry"]
            self.assertGreater(len(frames), 100, topic)
            poses = {}
            for t in telemetry:
                poses.setdefault(int(t["__log_time"]), []).append(t["tool_position_m"])
            matched = 0
            for f in frames:
                tool = next(x for x in f["transforms"] if x["child_frame_id"] == f"{side}_tool")
                self.assertEqual(tool["parent_frame_id"], f"{side}_base")
                stamp = tool["timestamp"]["sec"] * 1_000_000_000 + tool["timestamp"]["nsec"]
                self.assertEqual(stamp, int(f["__log_time"]), "a frame's stamp is its log time")
                here = [tool["translation"][a] for a in "xyz"]
                if stamp in poses:
                    matched += 1
                    self.assertTrue(any(max(abs(a - b) for a, b in zip(here, p)) < 1e-8
                                        for p in poses[stamp]), f"{topic}: {here}")
            self.assertGreater(matched, 50, topic)

    def test_the_default_rate_decimates_the_1khz_topics_and_says_so(self):
        # A pair other than "default": its live topics are prefixed with its name.
        rec, url = self.recorder()
        out = self.w.file("watch.json")
        watch = self.client("watch", url, "--out", out, "--max-s", "60")
        time.sleep(0.5)
        master, slave = self.pair(4, pair="liveB")
        self.finish(rec, master, slave)
        rc, text = watch.wait(30)
        self.assertEqual(rc, 0, text)
        with open(out) as f:
            got = json.load(f)
        self.assertTrue(any("at most 50 samples/s" in s["message"] for s in got["statuses"]),
                        got["statuses"])
        self.assertEqual(sorted(got["messages"]),
                         sorted(f"liveB/{t}" for t in PER_TICK + ["teleop/master_status",
                                                                  "teleop/slave_status"]))
        for t in (f"liveB/{t}" for t in PER_TICK):
            n = len(got["messages"][t])
            # 4 s at 50 Hz: 200 of the 4000 ticks (loose: start and end fall between intervals).
            self.assertGreaterEqual(n, 150, t)
            self.assertLessEqual(n, 215, t)
            # The rule holds on the receive times the viewer plots: >= 20 ms apart; in ticks,
            # about 1 in 20 (DDS delivers in small bursts, so single gaps vary).
            stamps = [int(m["__log_time"]) for m in got["messages"][t]]
            self.assertGreaterEqual(min(b - a for a, b in zip(stamps, stamps[1:])), 20_000_000, t)
            ticks = [int(m["seq"]) for m in got["messages"][t]]
            mean_gap = (ticks[-1] - ticks[0]) / (len(ticks) - 1)
            self.assertGreaterEqual(mean_gap, 18, t)
            self.assertLessEqual(mean_gap, 26, t)
        self.assertRegex(rec.stderr(), r"\d+ left out by the rate limit")

    def run_report(self, proc):
        text = proc.stderr()
        over = re.search(r"real time: (\d+) overruns; wake-up lateness p50 (\d+) us, p99 (\d+) us",
                         text)
        transit = re.search(r"transit p50 (\d+) us, p99 (\d+) us", text)
        self.assertTrue(over and transit, text)
        return {"overruns": int(over.group(1)), "late_p99": int(over.group(3)),
                "transit_p50": int(transit.group(1)), "transit_p99": int(transit.group(2))}

    def timed_run(self, stuck_viewers):
        self.domain = free_domain()
        rec, url = self.recorder("--serve-rate", "0")
        stuck = [self.client("stuck", url) for _ in range(stuck_viewers)]
        time.sleep(0.5)
        master, slave = self.pair(12)
        if stuck:
            # Each subscribed to the pair's channels once they appeared. The client prints a
            # running count per advertisement, and the channels come in batches as the topics
            # appear (seen: 0, 5, 7), so the count passes 6 rather than stopping at it.
            def subscribed(c):
                return max([int(n) for n in re.findall(r"stuck: subscribed (\d+)", c.text())],
                           default=0)
            for c in stuck:
                deadline = time.monotonic() + 20
                while subscribed(c) < 6 and time.monotonic() < deadline:
                    time.sleep(0.1)
                self.assertGreaterEqual(subscribed(c), 6, c.text())
        # At full rate the stuck viewers' first seconds cost CPU (about 15 MB sent before they
        # are dropped); on a machine at load 25 the recorder's DDS threads then missed samples
        # once (the nodes' histories moved on). Its own queues must never drop.
        self.finish(rec, master, slave, loss_ok=True)
        reports = {"master": self.run_report(master), "slave": self.run_report(slave)}
        dropped = len(re.findall(r"live view: client \S+ dropped", rec.stderr()))
        return reports, dropped, rec.stderr()

    def test_a_viewer_that_never_reads_is_dropped_and_the_pair_timing_does_not_change(self):
        base, base_dropped, _ = self.timed_run(0)
        stuck, dropped, text = self.timed_run(2)
        print(f"live view timing: no viewer {base}; two stuck viewers {stuck} "
              f"({dropped} dropped)", file=sys.stderr)
        self.assertEqual(base_dropped, 0)
        self.assertEqual(dropped, 2, text)
        for side in ("master", "slave"):
            b, s = base[side], stuck[side]
            # Loose bounds for a shared 2-core machine, where runs without any viewer differ by
            # hundreds of overruns (BENCHMARKS.md, "Live view"): what they catch is a pair held
            # up by a viewer, which would show as seconds of overruns and latency (and the
            # loss check, asserted by finish(), as a recorder that stopped taking samples).
            self.assertLessEqual(s["overruns"], 2 * b["overruns"] + 1500, side)
            self.assertLessEqual(s["transit_p50"], 2 * b["transit_p50"] + 5000, side)
            self.assertLessEqual(s["transit_p99"], 2 * b["transit_p99"] + 50_000, side)

    def test_bad_client_input_gets_a_status_or_a_closed_connection_never_a_crash(self):
        rec, url = self.recorder("--serve-rate", "0")
        master, slave = self.pair(25)
        wait_for(rec, r"slave_node seen", 30)
        wait_for(rec, r"master_node seen", 30)
        before = peak_rss_mb(rec.pid)
        c = self.client("hostile", url)
        rc, text = c.wait(120)
        after = peak_rss_mb(rec.pid)
        print(f"live view: recorder peak RSS {before:.0f} MB before the hostile clients, "
              f"{after:.0f} MB after", file=sys.stderr)
        # The 100 MB message was refused from its frame header, never buffered.
        bound_mb = 40
        if nodes.under_sanitizer("the recorder's memory bound is scaled x3 (ASan's shadow "
                                 "memory and quarantine)"):
            bound_mb *= 3
        self.assertLess(after - before, bound_mb, "recorder memory grew under hostile clients")
        self.assertEqual(rc, 0, text)
        self.assertIn("hostile: 18 cases held", text)
        self.assertIsNone(rec.p.poll(), rec.stderr())
        # The pair has done its part once the client is through (its 25 s are an upper bound
        # for the client's cases): ended now, by SIGINT, as a user would.
        for p in (master, slave):
            p.signal(signal.SIGINT)
        # The hostile client (a thousand connections, 100 MB) shares the two cores: on a loaded
        # machine the recorder's DDS threads may miss samples meanwhile; its own queues may not.
        self.finish(rec, master, slave, loss_ok=True)
        self.assertRegex(rec.stderr(), r"[1-9]\d* refused, \d+ dropped as too slow, [1-9]\d* for "
                                       r"flooding")

    @nodes.shares_the_machine("argument checks: no pair runs")
    def test_bad_serve_arguments_are_one_line_and_exit_2(self):
        blocker = self.w.start("teleop_record", ["--serve", "127.0.0.1:0", "--domain",
                                                 str(self.domain), "--quiet", "--duration", "30"])
        port = wait_for(blocker, r"ws://127\.0\.0\.1:(\d+)", 30).group(1)
        cases = [(["--serve", "localhost:8765"], "IPv4"), (["--serve", "70000"], "port"),
                 (["--serve", "1.2.3:80"], "IPv4"), (["--serve", "8765x"], "port"),
                 (["--serve", f"127.0.0.1:{port}"], "cannot listen on"),
                 (["--serve", "9", "--serve-rate", "-1"], "--serve-rate")]
        for args, word in cases:
            with self.subTest(args=args):
                r = subprocess.run([nodes.BIN["teleop_record"], *args, "--domain",
                                    str(self.domain)], capture_output=True, text=True, timeout=30)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                self.assertIn(word, r.stderr)


def need_client(_args):
    missing = client_missing()
    if missing and shutil.which("npm"):  # a fresh clone: install the pinned packages
        subprocess.run(["bash", os.path.join(nodes.ROOT, "tests", "liveview", "install.sh")],
                       check=False, timeout=600)
        missing = client_missing()
    if missing:
        print(f"test_liveview: SKIPPED: {missing}", file=sys.stderr)
        sys.exit(77)


if __name__ == "__main__":
    nodes.main(before_tests=need_client, verbosity=2)
