#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""DDS Security with real processes: identities made by scripts/make_certs.sh (a test CA, and
an unrelated second CA), master_node/slave_node on the secure profiles, and a third participant
(tests/tools/dds_probe) that tries to read and inject.

  * the secure pair runs the paper scenario: lock-step equal to teleop_sim exactly, and a short
    real-time run with the usual results;
  * a participant without credentials (plain loopback profile), or with a certificate of the
    other CA, receives nothing from the state topics and reaches no node with what it publishes
    (the nodes count no rejected sample), while the same probes against a plain pair do both;
  * valid credentials without the permission: the writer (or reader) is refused, while the
    identity that holds the permission gets it and is heard; the recorder, a legitimate reader
    of the master's state, cannot even create a writer for its forgeries; permissions granted
    for domain N (make_certs.sh --domain N) refuse entities on domain M, and with --partition
    every entity outside the pair's partition;
  * the governance protects the teleop topics' submessages, discovery and liveliness with
    ENCRYPT_WITH_ORIGIN_AUTHENTICATION (receiver-specific MACs), payloads with ENCRYPT;
  * teleop_record with the recorder identity records a secure real-time run without loss;
  * make_certs.sh: loopback-only profiles with the three plugins, idempotent, one-line error
    without openssl; a deployment PKI has master, slave and recorder only (the test identities
    come with --test-identities, which this test uses).

Usage: test_security.py --bin-dir BUILD_DIR [--part all|alone|shared] [unittest args].
Exit 77 (skipped) only when openssl is missing.
"""
import glob
import hashlib
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nodes  # noqa: E402
from nodes import PAPER, Workdir, columns, free_domain, node_args  # noqa: E402

MAKE_CERTS = os.path.join(nodes.ROOT, "scripts", "make_certs.sh")
LOOPBACK = os.path.join(nodes.ROOT, "config", "fastdds", "loopback.xml")
STATE = ("teleop/master_state", "teleop/slave_state")
IDENTITIES = ("master", "slave", "recorder", "operator", "intruder", "rogue")
DEPLOYMENT = ("master", "slave", "recorder", "operator")
# The test PKI grants the domains nodes.free_domain() picks from (a deployment's grants one).
TEST_DOMAINS = "20-231"
MAKE_CERTS_ARGS = ("--test-identities", "--domain", TEST_DOMAINS)
INJECTED = 800  # garbage samples each injector publishes per state topic


class Probe(nodes.Proc):
    """dds_probe with its stdout (the report) kept in a file; ended by PID like every Proc."""

    def __init__(self, args, workdir):
        self.name = "dds_probe"
        n = len(os.listdir(workdir))
        self.err_path = os.path.join(workdir, f"probe.{n}.stderr")
        self.out_path = os.path.join(workdir, f"probe.{n}.stdout")
        self.err = open(self.err_path, "w")
        self.out = open(self.out_path, "w")
        self.p = subprocess.Popen([nodes.BIN["dds_probe"], *args], stdout=self.out,
                                  stderr=self.err, stdin=subprocess.DEVNULL)
        self.entities = sum(a in ("--subscribe", "--publish") for a in args)

    def wait_ready(self, timeout=30):
        """Until the participant and every reader/writer is created (or refused)."""
        deadline = time.monotonic() + timeout
        while True:
            with open(self.out_path) as f:
                text = f.read()
            if ("participant created" in text and
                    len(re.findall(r"^(reader|writer) \S+ (created|refused)", text, re.M))
                    >= self.entities):
                return
            assert self.p.poll() is None, f"dds_probe exited {self.p.returncode}:\n{text}"
            assert time.monotonic() < deadline, f"dds_probe not ready in {timeout} s:\n{text}"
            time.sleep(0.05)

    def report(self, timeout=60):
        rc = self.wait(timeout)
        self.out.flush()
        with open(self.out_path) as f:
            text = f.read()
        assert rc == 0, f"dds_probe exited {rc}:\n{text}\n{self.stderr()}"
        return text

    def close(self):
        super().close()
        self.out.close()


def readers(report):
    """{topic: (well-formed samples received (a node's), garbage received (a probe's),
    most writers matched)}"""
    found = re.finditer(r"^reader (\S+) received (\d+) wellformed (\d+) matched (\d+)"
                        r" malformed (\d+)$", report, re.M)
    out = {m[1]: (int(m[3]), int(m[2]) - int(m[3]), int(m[4])) for m in found}
    # Every reader line parsed: a format change must fail here, not read as "heard nothing".
    assert len(out) == len(re.findall(r"^reader \S+ received ", report, re.M)), report
    return out


def writers(report):
    """{topic: (published, failed, most readers matched)}"""
    return {m[1]: (int(m[2]), int(m[3]), int(m[4])) for m in
            re.finditer(r"^writer (\S+) published (\d+) failed (\d+) matched (\d+)$", report, re.M)}


def created(report, kind, topic):
    """True if the probe created its reader/writer on topic, False if refused."""
    m = re.search(rf"^{kind} {re.escape(topic)} (created|refused)", report, re.M)
    assert m, f"no {kind} line for {topic} in:\n{report}"
    return m[1] == "created"


def link(stderr):
    """(received, lost, rejected) from a node's summary."""
    m = re.search(r"link: (\d+) samples received, (\d+) lost, (\d+) rejected", stderr)
    assert m, stderr
    return int(m[1]), int(m[2]), int(m[3])


def rms(values):
    return math.sqrt(sum(v * v for v in values) / len(values))


class Security(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.certs = os.path.join(cls.tmp.name, "certs")
        r = subprocess.run(["bash", MAKE_CERTS, cls.certs, *MAKE_CERTS_ARGS],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        cls.make_certs_output = r.stdout

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def quiet_domain(self):
        """A free_domain() on which a plain listener hears no state topic for 1 s: the machine
        is shared, and another test's plain pair on the same domain would be heard (and would
        hear the probes)."""
        for _ in range(5):
            domain = free_domain()
            r = self.probe(LOOPBACK, domain, "--subscribe", STATE[0], "--subscribe", STATE[1],
                           "--seconds", "1").report()
            if all(v == (0, 0, 0) for v in readers(r).values()):
                return domain
        self.fail("no quiet DDS domain found in 5 tries")

    def profile(self, identity):
        return os.path.join(self.certs, f"{identity}.xml")

    def probe(self, profile, domain, *args):
        p = Probe(["--dds-profile", profile, "--domain", str(domain), *args], self.w.path)
        self.w.procs.append(p)
        return p

    def node(self, name, domain, clock, duration, csv_path, profile, extra=()):
        args = node_args(domain, clock, duration, csv_path, extra, peer_timeout=30)
        if profile:
            args += ["--dds-profile", profile]
        return self.w.start(name, args)

    # -- make_certs.sh ---------------------------------------------------------------------

    @nodes.shares_the_machine("files only")
    def test_make_certs_output_is_complete_loopback_only_and_idempotent(self):
        for identity in IDENTITIES:
            with open(self.profile(identity)) as f:
                text = f.read()
            # Loopback only: every address in the profile is 127.0.0.1, no multicast locator,
            # and the built-in transports (multicast discovery on every interface) are off.
            self.assertEqual(set(re.findall(r"<address>([^<]*)</address>", text)), {"127.0.0.1"})
            self.assertNotIn("multicast", re.sub(r"<!--.*?-->", "", text, flags=re.S).lower())
            self.assertIn("<useBuiltinTransports>false</useBuiltinTransports>", text)
            self.assertIn('profile_name="teleop_participant"', text)
            props = dict(re.findall(r"<name>([^<]*)</name>\s*<value>([^<]*)</value>", text))
            self.assertEqual(props["dds.sec.auth.plugin"], "builtin.PKI-DH")
            self.assertEqual(props["dds.sec.access.plugin"], "builtin.Access-Permissions")
            self.assertEqual(props["dds.sec.crypto.plugin"], "builtin.AES-GCM-GMAC")
            uris = [v for v in props.values() if v.startswith("file:")]
            self.assertEqual(len(uris), 6, props)
            for uri in uris:
                path = uri[len("file://"):]
                self.assertTrue(os.path.isabs(path) and os.path.isfile(path), uri)
        # Run again: nothing is issued or signed anew, no file changes.
        def digest():
            sums = {}
            for f in glob.glob(os.path.join(self.certs, "**", "*"), recursive=True):
                if os.path.isfile(f):
                    with open(f, "rb") as data:
                        sums[f] = hashlib.sha256(data.read()).hexdigest()
            return sums
        before = digest()
        r = subprocess.run(["bash", MAKE_CERTS, self.certs, *MAKE_CERTS_ARGS],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertNotRegex(r.stdout, r"issued|signed")
        self.assertRegex(self.make_certs_output, r"issued .*CN=master")
        self.assertEqual(digest(), before)
        # Without openssl: one line naming it, exit 1, nothing written.
        empty = os.path.join(self.w.path, "no_openssl")
        r = subprocess.run(["/bin/bash", MAKE_CERTS, empty], capture_output=True, text=True,
                           env={"PATH": "/nonexistent"}, timeout=60)
        self.assertEqual(r.returncode, 1)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn("openssl not found", r.stderr)
        self.assertFalse(os.path.exists(empty))

    @nodes.shares_the_machine("files only")
    def test_governance_origin_authenticates_the_teleop_topics(self):
        with open(os.path.join(self.certs, "governance.xml")) as f:
            text = re.sub(r"<!--.*?-->", "", f.read(), flags=re.S)
        # One domain rule, one topic rule (teleop/*): what the kinds below apply to.
        self.assertEqual(re.findall(r"<topic_expression>([^<]*)<", text), ["teleop/*"])
        kinds = dict(re.findall(r"<(\w+_protection_kind)>([^<]*)<", text))
        origin = "ENCRYPT_WITH_ORIGIN_AUTHENTICATION"
        self.assertEqual(kinds, {"discovery_protection_kind": origin,
                                 "liveliness_protection_kind": origin,
                                 "rtps_protection_kind": "NONE",
                                 "metadata_protection_kind": origin,
                                 # DDS Security has no origin-authenticated payload kind.
                                 "data_protection_kind": "ENCRYPT"})
        for tag in ("enable_discovery_protection", "enable_liveliness_protection",
                    "enable_read_access_control", "enable_write_access_control",
                    "enable_join_access_control"):
            self.assertIn(f"<{tag}>true</{tag}>", text)
        self.assertIn("<allow_unauthenticated_participants>false<", text)

    @nodes.shares_the_machine("files only")
    def test_deployment_pki_has_no_test_identities(self):
        out = os.path.join(self.w.path, "deployment")
        r = subprocess.run(["bash", MAKE_CERTS, out], capture_output=True, text=True,
                           timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        made = sorted(os.listdir(out))
        for identity in DEPLOYMENT:
            self.assertIn(f"{identity}.xml", made)
            with open(os.path.join(out, identity, "permissions.xml")) as f:
                grants = re.sub(r"<!--.*?-->", "", f.read(), flags=re.S)
            # Domain 0 only (the default), and any pair's partition unless one is asked for.
            self.assertEqual(re.findall(r"<domains>\s*(.*?)\s*</domains>", grants, re.S),
                             ["<id>0</id>"])
            self.assertEqual(set(re.findall(r"<partition>(.*?)</partition>", grants)),
                             {"teleop.pair.*"})
        for extra in ("intruder", "intruder.xml", "rogue", "rogue.xml", "rogue_ca"):
            self.assertNotIn(extra, made)
        # Bad arguments: one line naming the problem, exit 2.
        for bad in (["--domain", "233"], ["--domain", "7-3"], ["--partition", "a.b"],
                    ["--protection", "sign"], ["--domain"]):
            r = subprocess.run(["bash", MAKE_CERTS, out, *bad], capture_output=True,
                               text=True, timeout=60)
            self.assertEqual(r.returncode, 2, (bad, r.stderr))
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
            self.assertIn(bad[0], r.stderr)

    # -- the secure pair -------------------------------------------------------------------

    @nodes.shares_the_machine("lock-step: simulated time")
    def test_secure_lockstep_pair_equals_teleop_sim_exactly(self):
        duration = 20  # the paper's whole scenario
        sim = self.w.file("sim.csv")
        r = subprocess.run([nodes.BIN["teleop_sim"], "--config", PAPER, "--duration",
                            str(duration), "--csv", sim, "--quiet"], capture_output=True,
                           text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        domain = self.quiet_domain()
        m_csv, s_csv = self.w.file("m.csv"), self.w.file("s.csv")
        slave = self.node("slave_node", domain, "lockstep", duration, s_csv,
                          self.profile("slave"))
        master = self.node("master_node", domain, "lockstep", duration, m_csv,
                           self.profile("master"))
        for p in (master, slave):
            self.assertEqual(p.wait(150), 0, p.stderr())
            self.assertIn(f"finished after {duration * 1000} ticks", p.stderr())
            self.assertIn(" 0 lost, 0 rejected", p.stderr())
        for path in (m_csv, s_csv):
            self.assertIsNone(nodes.sim_mismatch(path, sim))

    def run_realtime_pair_with_probes(self, secure, duration):
        """A real-time pair (secure or plain) with, during the run: a plain probe and a rogue
        probe each reading both state topics and injecting garbage into both, and a recorder
        probe reading them. Returns (master, slave, reports, m_csv, s_csv)."""
        domain = self.quiet_domain()
        m_csv, s_csv = self.w.file("m.csv"), self.w.file("s.csv")
        rt = ["--rt-priority", "20"]
        # The listeners first, ready before the nodes start: setting up a secure participant
        # takes a few hundred ms of CPU, which on a loaded 2-CPU machine would otherwise land
        # in the pair's first ticks (and trip its 50 ms watchdog). They outlast the run. The
        # injectors start with the nodes (set up while the pair is still in its 1-2 s start
        # handshake) and publish from 2.5 s on for 4 s: within the run.
        listen = ["--subscribe", STATE[0], "--subscribe", STATE[1], "--seconds",
                  str(duration + 6)]
        inject = ["--publish", STATE[0], "--publish", STATE[1], "--garbage", "--count",
                  str(INJECTED), "--rate", "200", "--delay", "2.5", "--match-wait", "1",
                  "--seconds", "1"]
        probes = {"plain": self.probe(LOOPBACK, domain, *listen)}
        if secure:
            probes["rogue"] = self.probe(self.profile("rogue"), domain, *listen)
            probes["recorder"] = self.probe(self.profile("recorder"), domain, *listen)
            # A legitimate reader of the master's state (the recorder's identity) tries to
            # forge it to the slave: copies of the genuine samples it reads, far in the future.
            # Set up with the listeners (authenticating to both nodes costs them CPU).
            probes["recorder_forge"] = self.probe(
                self.profile("recorder"), domain, "--publish", STATE[0], "--forge",
                "future-stamp", "--count", "5", "--rate", "100", "--delay", "2.5",
                "--match-wait", "1", "--seconds", str(duration + 6))
        for p in probes.values():
            p.wait_ready()
        slave = self.node("slave_node", domain, "realtime", duration, s_csv,
                          self.profile("slave") if secure else None, rt)
        master = self.node("master_node", domain, "realtime", duration, m_csv,
                           self.profile("master") if secure else None, rt)
        # Reading and injecting are separate participants: one would hear its own writer.
        probes["plain_inject"] = self.probe(LOOPBACK, domain, *inject)
        if secure:
            probes["rogue_inject"] = self.probe(self.profile("rogue"), domain, *inject)

        for p in (master, slave):
            self.assertEqual(p.wait(90), 0, p.stderr())
        reports = {k: p.report() for k, p in probes.items()}
        return master, slave, reports, m_csv, s_csv

    def test_secure_realtime_pair_outsiders_can_neither_read_nor_inject(self):
        duration = 5
        master, slave, reports, m_csv, s_csv = self.run_realtime_pair_with_probes(True, duration)
        ticks = duration * 1000
        # Under a sanitizer the secure link cannot carry 1 kHz (2026-12-16 and -24: 1-2 % of
        # the samples arrived in time): what stays checked is who can read and inject.
        in_time = not nodes.under_sanitizer("the secure real-time pair is not checked for "
                                            "samples in time, only for who reads and injects")
        for p in (master, slave):
            received, lost, rejected = link(p.stderr())
            self.assertEqual(rejected, 0, f"{p.name} rejected injected samples:\n{p.stderr()}")
            # Only the peer's samples: at most one per tick, and nearly all of them arrived.
            self.assertLessEqual(received, ticks, p.stderr())
            if in_time:
                self.assertGreater(received, 0.95 * (ticks - 250), p.stderr())
        for who in ("plain", "rogue"):
            r, i = reports[who], reports[who + "_inject"]
            for topic in STATE:
                self.assertTrue(created(r, "reader", topic), r)
                self.assertTrue(created(i, "writer", topic), i)
                # Nothing from the nodes; all of its own kind's garbage (so it was listening,
                # matched, during the run), and that injector is all it matched.
                self.assertEqual(readers(r)[topic], (0, INJECTED, 1), f"{who} on {topic}:\n{r}")
                # Its injector matched that listener only, never a node.
                self.assertEqual(writers(i)[topic], (INJECTED, 0, 1), f"{who} on {topic}:\n{i}")
        # The recorder identity (same probe, valid credentials, read permission) hears the
        # nodes, and nothing of the plain or rogue garbage.
        for topic in STATE:
            well_formed, garbage, matched = readers(reports["recorder"])[topic]
            self.assertEqual((garbage, matched), (0, 1), reports["recorder"])
            # (It may be matched a little after a node starts publishing: VOLATILE.)
            self.assertGreater(well_formed, ticks // 2, reports["recorder"])
        # The recorder identity may read the master's state but not publish it: its forger
        # gets no writer, and the slave saw no hostile input at all.
        self.assertFalse(created(reports["recorder_forge"], "writer", STATE[0]),
                         reports["recorder_forge"])
        for p in (master, slave):
            self.assertNotIn("hostile or broken input", p.stderr())
        if not in_time:
            return  # the run's own quality needs real time, which ASan does not keep
        # And the run is the paper scenario as usual: estimates converge, the slave tracks.
        m, s = columns(m_csv), columns(s_csv)
        self.assertEqual(len(m["t"]), ticks)
        self.assertEqual(len(s["t"]), ticks)
        after = [i for i, t in enumerate(m["t"]) if t >= 0.5]
        self.assertLess(rms([m["Fh_hat"][i] - m["Fh"][i] for i in after]), 2.0)
        self.assertLess(rms([s["Fe_hat"][i] - s["Fe"][i] for i in after]), 2.0)
        lag = sorted(s["tick"][i] - s["peer_seq"][i] for i in range(1000, ticks))
        d = int(lag[len(lag) // 2])
        self.assertIn(d, (249, 250, 251))
        free = [i for i in range(1000, ticks) if s["Fe"][i] == 0.0]
        self.assertLess(rms([s["xs"][i] - m["xm"][i - d] for i in free]), 5e-3)
        self.assertTrue(all(x == 2 for x in m["mode"][1000:]), "master left RUNNING")

    def test_plain_pair_is_open_to_the_same_probe(self):
        # The control for the test above: the same plain probe against a plain pair reads both
        # state topics and its garbage reaches both nodes (rejected and counted there).
        master, slave, reports, _, _ = self.run_realtime_pair_with_probes(False, 3)
        r = reports["plain"]
        for topic in STATE:
            well_formed, garbage, matched = readers(r)[topic]
            self.assertEqual((garbage, matched), (INJECTED, 2), r)  # the node's and the probe's
            self.assertGreater(well_formed, 2000, r)
            self.assertEqual(writers(reports["plain_inject"])[topic], (INJECTED, 0, 2), reports)
        for p in (master, slave):
            rejected = link(p.stderr())[2]
            self.assertGreater(rejected, 0, p.stderr())
            self.assertLessEqual(rejected, INJECTED, p.stderr())

    def test_recorder_identity_records_a_secure_real_time_run_without_loss(self):
        # teleop_record with recorder.xml: read-only on the nodes' topics (it publishes only its
        # own teleop/recorder_status), and it still records every sample of both nodes.
        if not os.path.exists(nodes.BIN["teleop_record"]):
            self.skipTest("teleop_record is not built")
        domain = self.quiet_domain()
        out = self.w.file("secure.mcap")
        rec = self.w.start("teleop_record", ["--out", out, "--domain", str(domain), "--quiet",
                                             "--dds-profile", self.profile("recorder")])
        nodes.wait_for_line(rec, r"^teleop_record: ready:", 30)
        # --wait-for-recorder: the nodes hold tick 0 until the recorder reads them (they read
        # its teleop/recorder_status: granted to both).
        wait = ["--wait-for-recorder"]
        slave = self.node("slave_node", domain, "realtime", 3, None, self.profile("slave"), wait)
        master = self.node("master_node", domain, "realtime", 3, None, self.profile("master"),
                           wait)
        for p in (master, slave):
            self.assertEqual(p.wait(90), 0, p.stderr())
        lossless = not nodes.under_sanitizer(
            "the secure 1 kHz recording is checked for samples, not for no loss (the secure "
            "recorder cannot keep up in real time at ASan's speed)")
        rc = rec.wait(60)
        if lossless or "loss check FAILED" not in rec.stderr():
            self.assertEqual(rc, 0, rec.stderr())
        checks = re.findall(r"^teleop_record:\s+(teleop/\w+)\s+expected\s+(\d+) recorded\s+(\d+)",
                            rec.stderr(), re.M)
        self.assertEqual(sorted(t for t, _, _ in checks),
                         sorted(["teleop/master_state", "teleop/master_telemetry",
                                 "teleop/slave_state", "teleop/slave_telemetry"]), rec.stderr())
        for topic, expected, recorded in checks:
            # What each node wrote (its finished Status): every tick, unless the node's own
            # hand-off queues overflowed at ASan's speed.
            if lossless:
                self.assertEqual(int(expected), 3000, rec.stderr())
            else:
                self.assertLessEqual(int(expected), 3000, rec.stderr())
            if lossless:
                self.assertEqual((topic, int(recorded)), (topic, int(expected)), rec.stderr())
            else:
                self.assertGreater(int(recorded), 0, rec.stderr())
        if lossless:
            self.assertIn("loss check passed", rec.stderr())

    def test_only_the_operator_identity_commands_a_secure_master(self):
        # teleop_ctl with operator.xml reaches a secure real-time master (it may publish
        # teleop/operator_command, the master may read it); with the intruder's identity (valid,
        # granted nothing to publish) it cannot even create its writer.
        domain = self.quiet_domain()
        slave = self.node("slave_node", domain, "realtime", 6, None, self.profile("slave"))
        master = self.node("master_node", domain, "realtime", 6, None, self.profile("master"))
        ctl = [nodes.BIN["teleop_ctl"], "--domain", str(domain), "--timeout", "4"]
        ok = subprocess.run(ctl + ["clutch", "--dds-profile", self.profile("operator")],
                            capture_output=True, text=True, timeout=30)
        bad = subprocess.run(ctl + ["clutch", "--dds-profile", self.profile("intruder")],
                             capture_output=True, text=True, timeout=30)
        for p in (master, slave):
            self.assertEqual(p.wait(90), 0, p.stderr())
        self.assertEqual(ok.returncode, 0, ok.stdout + ok.stderr)
        self.assertNotEqual(bad.returncode, 0, bad.stdout + bad.stderr)
        self.assertIn("cannot create a writer on 'teleop/operator_command'", bad.stderr)
        self.assertIn("operator: 1 command(s) applied, 0 rejected", master.stderr())

    # -- permissions -----------------------------------------------------------------------

    @nodes.shares_the_machine("probes with 8 s to match")
    def test_permissions_refuse_what_is_not_granted(self):
        domain = self.quiet_domain()
        count = "300"
        # Valid credentials, no permission: refused at creation.
        intruder = self.probe(self.profile("intruder"), domain, "--publish", STATE[0],
                              "--publish", STATE[1], "--subscribe", STATE[0],
                              "--subscribe", "teleop/master_status", "--seconds", "1")
        slave_as_master = self.probe(self.profile("slave"), domain, "--publish", STATE[0],
                                     "--subscribe", STATE[1], "--seconds", "1")
        recorder_writes = self.probe(self.profile("recorder"), domain, "--publish", STATE[1],
                                     "--seconds", "1")
        # Granted: master publishes its topic, the recorder reads it. Beside them a rogue
        # (other CA, master's subject name, full permissions under its own CA) publishes on
        # the same topic, and a second rogue, a plain participant and the recorder listen.
        listen = ["--subscribe", STATE[0], "--seconds", "12"]
        recorder = self.probe(self.profile("recorder"), domain, *listen)
        rogue_listener = self.probe(self.profile("rogue"), domain, *listen)
        plain_listener = self.probe(LOOPBACK, domain, *listen)
        master = self.probe(self.profile("master"), domain, "--publish", STATE[0], "--count",
                            count, "--match-wait", "8", "--seconds", "1")
        rogue = self.probe(self.profile("rogue"), domain, "--publish", STATE[0], "--count",
                           count, "--match-wait", "8", "--seconds", "1")

        r = intruder.report()
        self.assertFalse(created(r, "writer", STATE[0]), r)
        self.assertFalse(created(r, "writer", STATE[1]), r)
        self.assertFalse(created(r, "reader", STATE[0]), r)
        self.assertTrue(created(r, "reader", "teleop/master_status"), r)  # what it is granted
        r = slave_as_master.report()
        self.assertFalse(created(r, "writer", STATE[0]), r)  # the slave cannot pose as master
        self.assertFalse(created(r, "reader", STATE[1]), r)  # nor read its own topic back
        r = recorder_writes.report()
        self.assertFalse(created(r, "writer", STATE[1]), r)  # the recorder only reads
        r = master.report()
        self.assertTrue(created(r, "writer", STATE[0]), r)
        self.assertEqual(writers(r)[STATE[0]], (int(count), 0, 1), r)  # the recorder only
        r = rogue.report()
        self.assertTrue(created(r, "writer", STATE[0]), r)
        self.assertEqual(writers(r)[STATE[0]], (int(count), 0, 1), r)  # the other rogue only
        # Each side hears exactly its own CA's writer: the recorder master's samples only, the
        # rogue listener the rogue's only (its credentials work, within its own CA), the plain
        # listener nothing.
        self.assertEqual(readers(recorder.report())[STATE[0]], (int(count), 0, 1))
        self.assertEqual(readers(rogue_listener.report())[STATE[0]], (int(count), 0, 1))
        self.assertEqual(readers(plain_listener.report())[STATE[0]], (0, 0, 0))

    @nodes.shares_the_machine("probes with 4 s to match")
    def test_permissions_hold_for_their_domain_and_partition_only(self):
        # A PKI granted for domain N (make_certs.sh --domain N): the master's writer and the
        # slave's reader on teleop/master_state match and deliver on N, and not on M. (Fast
        # DDS 2.9.1 does not check the domain when creating its own entities, so on M they are
        # created; each participant's peers check its permissions for their domain and refuse
        # it: docs/security.md.)
        granted = free_domain()
        other = granted + 1 if granted < 231 else granted - 1
        out = os.path.join(self.w.path, "pki")
        r = subprocess.run(["bash", MAKE_CERTS, out, "--domain", str(granted)],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        prof = lambda who: os.path.join(out, f"{who}.xml")  # noqa: E731

        def pair(domain, name="default"):
            """(reader's (well-formed, garbage, matched) or None if refused, writer's
            (published, failed, matched) or None if refused), both probes in pair `name`."""
            reader = self.probe(prof("slave"), domain, "--subscribe", STATE[0], "--seconds", "6",
                                "--pair", name)
            writer = self.probe(prof("master"), domain, "--publish", STATE[0], "--count", "50",
                                "--match-wait", "4", "--seconds", "1", "--pair", name)
            r, w = reader.report(), writer.report()
            return (readers(r)[STATE[0]] if created(r, "reader", STATE[0]) else None,
                    writers(w)[STATE[0]] if created(w, "writer", STATE[0]) else None)

        self.assertEqual(pair(granted), ((50, 0, 1), (50, 0, 1)))
        reader, writer = pair(other)
        self.assertIn(reader, (None, (0, 0, 0)))   # refused, or never matched
        self.assertIn(writer, (None, (50, 0, 0)))
        # --partition NAME: the same grants, now for the pair's partition teleop.pair.NAME
        # only (re-signed in place); entities of another pair (the probes' default) get nothing
        # on N, those of pair NAME deliver.
        r = subprocess.run(["bash", MAKE_CERTS, out, "--domain", str(granted), "--partition",
                            "lab-1"], capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertNotIn("issued", r.stdout)  # the keys and certificates are kept
        with open(os.path.join(out, "master", "permissions.xml")) as f:
            grants = f.read()
        self.assertEqual(grants.count("<partition>teleop.pair.lab-1</partition>"), 2, grants)
        reader, writer = pair(granted)
        self.assertIn(reader, (None, (0, 0, 0)))
        self.assertIn(writer, (None, (50, 0, 0)))
        self.assertEqual(pair(granted, "lab-1"), ((50, 0, 1), (50, 0, 1)))


def need_openssl(_args):
    if shutil.which("openssl") is None:
        print("test_security: SKIPPED: openssl is not installed", file=sys.stderr)
        sys.exit(77)


if __name__ == "__main__":
    nodes.main(before_tests=need_openssl)
