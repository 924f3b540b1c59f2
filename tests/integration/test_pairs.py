#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Two pairs on one DDS domain and one network (loopback) never mix: each pair's endpoints are
in the DDS partition teleop.pair.<NAME> (--pair NAME, or the config key `pair`).

* LockStep: pairs A and B in lock-step at the same time: each node's CSV equals teleop_sim's,
  each node received exactly what its own peer published and nothing from another sender; one
  teleop_record records both on per-pair channels, a second records pair A only (no B
  samples); the loss check of every pair passes; export picks a pair with --pair and refuses to
  guess.
* RealTime: a real-time pair A runs to the end (exit 0, no safety fault, its link clean) while
  an unrelated pair B starts and ends on the same domain.
* Many: four lock-step pairs at once on one domain, each recorded by its own teleop_record
  (--pair, --wait-for-recorder): every node's CSV equals teleop_sim's and every recorder's loss
  check passes with each per-tick topic complete (BENCHMARKS.md section 8 measures 1-8 pairs);
  and a pair started after 16 other participants of its domain (16 recorders) still meets.
* BadInput: a bad pair name (command line or config) is one line and exit 2.

Usage: test_pairs.py --bin-dir BUILD_DIR [--part all|alone|shared] [unittest args]
"""
import os
import re
import signal
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nodes  # noqa: E402
from nodes import PAPER, Workdir, free_domain, node_args, wait_for_line  # noqa: E402

DELAY_TICKS = 250  # config/paper.yaml: 0.25 s each way at 1 kHz


def link(proc):
    """(received, from another sender, published state) from a node's summary."""
    found = re.search(r": link: (\d+) samples received, .* (\d+) from another sender .*"
                      r"published (\d+) state", proc.stderr())
    assert found, proc.stderr()
    return int(found.group(1)), int(found.group(2)), int(found.group(3))


def pair_sections(rec):
    """{pair: {topic: messages}} and {pair: {topic: (expected, recorded, verdict)}} from the
    recorder's per-pair summary."""
    counts, checks, verdicts = {}, {}, {}
    pair = None
    for line in rec.stderr().splitlines():
        m = re.match(r"^teleop_record: pair (\S+) \(DDS partition teleop\.pair\.(\S+)\):$", line)
        if m:
            assert m.group(1) == m.group(2), line
            pair = m.group(1)
            counts[pair], checks[pair] = {}, {}
            continue
        m = re.match(r"^teleop_record: pair (\S+): (loss check \w+)", line)
        if m:
            verdicts[m.group(1)] = m.group(2)
            continue
        m = re.match(r"^teleop_record:\s+(teleop/\w+)\s+(\d+) messages\s+\d+ bytes$", line)
        if m and pair:
            counts[pair][m.group(1)] = int(m.group(2))
        m = re.match(r"^teleop_record:\s+(teleop/\w+)\s+expected\s+(\d+) recorded\s+(\d+) "
                     r"\(session [0-9a-f]+\)\s+(ok|LOSS)$", line)
        if m and pair:
            checks[pair][m.group(1)] = (int(m.group(2)), int(m.group(3)), m.group(4))
    return counts, checks, verdicts


def info_pairs(text):
    """{(topic, pair): messages} from `teleop_record info`."""
    return {(t, p): int(n) for t, n, p in
            re.findall(r"^  (teleop/\w+)\s+\S+ \(omgidl\)\s+cdr\s+(\d+) .*  pair (\S+)$", text,
                       re.M)}


def run_tool(args, timeout=120):
    return subprocess.run([nodes.BIN["teleop_record"], *args], capture_output=True, text=True,
                          timeout=timeout)


def run_sim(w, duration):
    out = w.file("sim.csv")
    r = subprocess.run([nodes.BIN["teleop_sim"], "--config", PAPER, "--duration", str(duration),
                        "--csv", out, "--quiet"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return out


class Many(unittest.TestCase):
    PAIRS = 4

    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def test_four_recorded_lockstep_pairs_each_equal_teleop_sim(self):
        dur = 4
        domain = free_domain()
        sim = run_sim(self.w, dur)
        names = [f"p{i}" for i in range(self.PAIRS)]
        recs = {}
        for pair in names:
            recs[pair] = self.w.start("teleop_record", [
                "--out", self.w.file(f"{pair}.mcap"), "--domain", str(domain), "--quiet",
                "--pair", pair])
        for rec in recs.values():
            wait_for_line(rec, r"^teleop_record: ready:", 30)
        procs, csv = {}, {}
        for pair in names:
            csv[pair] = (self.w.file(f"m{pair}.csv"), self.w.file(f"s{pair}.csv"))
            extra = ["--pair", pair, "--wait-for-recorder"]
            procs[pair] = [
                self.w.start("slave_node", node_args(domain, "lockstep", dur, csv[pair][1],
                                                     extra=extra, peer_timeout=60)),
                self.w.start("master_node", node_args(domain, "lockstep", dur, csv[pair][0],
                                                      extra=extra, peer_timeout=60))]
        for pair in names:
            for p in procs[pair]:
                self.assertEqual(p.wait(180), 0, p.stderr())
            for path in csv[pair]:
                self.assertIsNone(nodes.sim_mismatch(path, sim))
            for p in procs[pair]:
                _, foreign, published = link(p)
                self.assertEqual((foreign, published), (0, dur * 1000), p.stderr())
        for pair, rec in recs.items():
            self.assertEqual(rec.wait(60), 0, rec.stderr())
            self.assertIn("loss check passed: nothing lost", rec.stderr())
            _, checks, verdicts = pair_sections(rec)
            self.assertEqual(verdicts, {pair: "loss check passed"}, rec.stderr())
            self.assertEqual(len(checks[pair]), 4, rec.stderr())
            for topic, (expected, got, verdict) in checks[pair].items():
                self.assertEqual((expected, got, verdict), (dur * 1000, dur * 1000, "ok"),
                                 f"{pair} {topic}")

    def test_a_pair_meets_with_sixteen_participants_before_it(self):
        # A participant's unicast discovery port is the first free one of its domain on the host
        # (participant index 0, 1, ...), and the initial peers 127.0.0.1 cover the indices
        # maxInitialPeersRange reaches. With 16 participants already there (16 recorders of other
        # pairs: 8 recorded pairs hold 24), a new pair's nodes take indices 16 and 17: a range of
        # 16 reaches neither, and they never met (BENCHMARKS.md section 8, 8 pairs).
        domain = free_domain()
        for k in range(16):
            rec = self.w.start("teleop_record", ["--out", self.w.file(f"idle{k}.mcap"),
                                                 "--domain", str(domain), "--quiet",
                                                 "--pair", f"idle{k}"])
            wait_for_line(rec, r"^teleop_record: ready:", 30)
        procs = [self.w.start(node, node_args(domain, "lockstep", 1, extra=["--pair", "late"],
                                              peer_timeout=15))
                 for node in ("slave_node", "master_node")]
        for p in procs:
            self.assertEqual(p.wait(60), 0, p.stderr())
            self.assertIn("finished after 1000 ticks", p.stderr())


class LockStep(unittest.TestCase):
    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def test_two_pairs_on_one_domain_stay_apart_and_record_per_pair(self):
        dur = 3
        domain = free_domain()
        sim = run_sim(self.w, dur)
        all_mcap, a_mcap = self.w.file("all.mcap"), self.w.file("a.mcap")
        rec_all = self.w.start("teleop_record", ["--out", all_mcap, "--domain", str(domain),
                                                 "--quiet"])
        rec_a = self.w.start("teleop_record", ["--out", a_mcap, "--domain", str(domain),
                                               "--quiet", "--pair", "A"])
        for rec in (rec_all, rec_a):
            wait_for_line(rec, r"^teleop_record: ready:", 30)
        self.assertIn("of pair A (DDS partition teleop.pair.A)", rec_a.stderr())
        # Pair A by --pair; pair B by the config key, which --pair would override (B's master
        # says --set pair=Z --pair B: the command line wins).
        how = {"A": (["--pair", "A"], ["--pair", "A"]),
               "B": (["--set", "pair=Z", "--pair", "B"], ["--set", "pair=B"])}
        csv, procs = {}, {}
        # Each slave is held (SIGSTOP) once both recorders that want its pair have its Status,
        # until both masters are seen too: then both pairs start together and every recorder's
        # readers are matched with every writer it records.
        for pair in ("A", "B"):
            csv[pair] = (self.w.file(f"m{pair}.csv"), self.w.file(f"s{pair}.csv"))
            slave = self.w.start("slave_node", node_args(domain, "lockstep", dur, csv[pair][1],
                                                         extra=how[pair][1]))
            for rec in (rec_all, rec_a) if pair == "A" else (rec_all,):
                wait_for_line(rec, rf"slave_node seen: .* pair {pair}$", 30, watch=[slave])
            slave.signal(signal.SIGSTOP)
            procs[pair] = [slave]
        try:
            for pair in ("A", "B"):
                master = self.w.start("master_node", node_args(
                    domain, "lockstep", dur, csv[pair][0], extra=how[pair][0]))
                for rec in (rec_all, rec_a) if pair == "A" else (rec_all,):
                    wait_for_line(rec, rf"master_node seen: .* pair {pair}$", 30, watch=[master])
                procs[pair].insert(0, master)
        finally:
            for pair in procs:
                procs[pair][-1].signal(signal.SIGCONT)
        for pair in ("A", "B"):
            for p in procs[pair]:
                self.assertEqual(p.wait(120), 0, p.stderr())
        for pair in ("A", "B"):
            master, slave = procs[pair]
            for path in csv[pair]:
                self.assertIsNone(nodes.sim_mismatch(path, sim))
            # No cross-talk: each node took exactly its own peer's ticks (all it published but
            # the last delay's worth, which no tick of the run needs) and none from another.
            m_recv, m_foreign, m_pub = link(master)
            s_recv, s_foreign, s_pub = link(slave)
            self.assertEqual((m_recv, m_foreign), (s_pub - DELAY_TICKS, 0), master.stderr())
            self.assertEqual((s_recv, s_foreign), (m_pub - DELAY_TICKS, 0), slave.stderr())
            self.assertEqual(m_pub, dur * 1000)

        for rec in (rec_all, rec_a):
            self.assertEqual(rec.wait(60), 0, rec.stderr())
            self.assertIn("loss check passed: nothing lost", rec.stderr())
        counts, checks, verdicts = pair_sections(rec_all)
        self.assertEqual(set(counts), {"A", "B"}, rec_all.stderr())
        self.assertEqual(verdicts, {"A": "loss check passed", "B": "loss check passed"})
        a_counts, a_checks, a_verdicts = pair_sections(rec_a)
        self.assertEqual(set(a_counts), {"A"}, rec_a.stderr())
        self.assertEqual(a_verdicts, {"A": "loss check passed"})
        for pair in ("A", "B"):
            self.assertEqual(len(checks[pair]), 4, rec_all.stderr())
            for topic, (expected, got, verdict) in checks[pair].items():
                self.assertEqual((got, verdict), (expected, "ok"), topic)
                self.assertEqual(got, dur * 1000, topic)
        self.assertEqual(a_checks["A"], checks["A"])

        # The files: per-pair channels in the first, pair A's alone in the second.
        r = run_tool(["info", all_mcap])
        self.assertEqual(r.returncode, 0, r.stderr)
        by_pair = info_pairs(r.stdout)
        for pair in ("A", "B"):
            for topic in ("teleop/master_state", "teleop/slave_telemetry"):
                self.assertEqual(by_pair[(topic, pair)], dur * 1000, r.stdout)
        r = run_tool(["info", a_mcap])
        self.assertEqual(r.returncode, 0, r.stderr)
        a_info = info_pairs(r.stdout)
        self.assertTrue(a_info, r.stdout)
        self.assertEqual({p for _, p in a_info}, {"A"}, r.stdout)
        self.assertEqual({t: n for (t, p), n in a_info.items()},
                         {t: n for (t, p), n in by_pair.items() if p == "A"})

        # Export: a file of two pairs needs --pair; each pair's table is that pair's run.
        r = run_tool(["export", all_mcap, "--csv", self.w.file("x.csv")])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn("holds several pairs (A, B): choose one with --pair NAME", r.stderr)
        r = run_tool(["export", all_mcap, "--csv", self.w.file("x.csv"), "--pair", "C"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("of pair C (pairs: A, B)", r.stderr)
        tables = {}
        for name, path, pair in (("allA", all_mcap, "A"), ("allB", all_mcap, "B"),
                                 ("a", a_mcap, None)):
            out = self.w.file(f"{name}.csv")
            r = run_tool(["export", path, "--csv", out] + (["--pair", pair] if pair else []))
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn(f"exported {dur * 1000} rows", r.stderr)
            with open(out) as f:
                tables[name] = f.read()
        self.assertEqual(tables["allA"], tables["a"])
        self.assertIsNone(nodes.sim_mismatch(self.w.file("allA.csv"), sim))
        self.assertIsNone(nodes.sim_mismatch(self.w.file("allB.csv"), sim))


class RealTime(unittest.TestCase):
    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def test_an_unrelated_pair_on_the_domain_does_not_disturb_a_running_pair(self):
        domain = free_domain()
        dur = 6
        # SCHED_FIFO where permitted (a warning otherwise), as integration.nodes.RealTime: a
        # host stall of 50 ms is a link loss of its own on this shared machine.
        rt = ["--rt-priority", "20"]
        a = [self.w.start(n, node_args(domain, "realtime", dur, extra=["--pair", "A", *rt]))
             for n in ("slave_node", "master_node")]
        time.sleep(1.5)
        # Pair B on the same domain, while A runs: starts, runs 2 s and ends.
        b = [self.w.start(n, node_args(domain, "realtime", 2, extra=["--pair", "B", *rt]))
             for n in ("slave_node", "master_node")]
        for p in b:
            self.assertEqual(p.wait(60), 0, p.stderr())
        for p in a:
            self.assertEqual(p.p.poll(), None, f"{p.name} of pair A ended while B ran:\n"
                                               f"{p.stderr()}")
        for p in a:
            self.assertEqual(p.wait(60), 0, p.stderr())
        # Under a sanitizer a tick can stall past the 50 ms watchdog (ASan's slowdown): a
        # link-lost fault is then the host's, and the pair must still be running at the end.
        no_fault = not nodes.under_sanitizer("pairs.RealTime: a link-lost fault is allowed, the "
                                             "pair must still run at exit")
        for pair, (slave, master) in (("A", a), ("B", b)):
            for p in (slave, master):
                if no_fault:
                    self.assertIn("safety: 0 fault(s); 1 peer session(s)", p.stderr())
                else:
                    self.assertIn("1 peer session(s)", p.stderr())
                self.assertIn("mode at exit: running", p.stderr())
            m_recv, m_foreign, m_pub = link(master)
            s_recv, s_foreign, s_pub = link(slave)
            # Best effort in real time: at most what the own peer sent, nothing from another.
            self.assertEqual((m_foreign, s_foreign), (0, 0), master.stderr() + slave.stderr())
            self.assertLessEqual(m_recv, s_pub)
            self.assertLessEqual(s_recv, m_pub)
            # (the last delay's worth is still held when the run ends)
            self.assertGreater(m_recv, 0.98 * (s_pub - DELAY_TICKS), master.stderr())
            self.assertGreater(s_recv, 0.98 * (m_pub - DELAY_TICKS), slave.stderr())


class BadInput(unittest.TestCase):
    def run_node(self, *args):
        return subprocess.run([nodes.BIN["master_node"], "--config", PAPER, "--clock", "lockstep",
                               "--duration", "0.01", "--domain", str(free_domain()),
                               "--peer-timeout", "0.5", *args],
                              capture_output=True, text=True, timeout=60)

    def test_bad_pair_names(self):
        for args, what in ((["--pair", "a b"], "--pair: expected a pair name"),
                           (["--pair", "x" * 33], "--pair: expected a pair name"),
                           (["--pair", "teleop.*"], "--pair: expected a pair name"),
                           (["--set", "pair=a/b"], "paper.yaml: pair: expected a pair name"),
                           (["--set", "pair={x: 1}"], "paper.yaml: pair: expected a pair name")):
            with self.subTest(args=args):
                r = self.run_node(*args)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                self.assertIn(what, r.stderr)
        r = run_tool(["--out", "/tmp/never.mcap", "--pair", "no*pe"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--pair: expected a pair name", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)


if __name__ == "__main__":
    nodes.main()
