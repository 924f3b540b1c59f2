#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""teleop_record with real master_node/slave_node processes over Fast DDS (loopback profile).

Usage: test_recorder.py --bin-dir BUILD_DIR [--part all|alone|shared]
       [--compressions none,zstd,lz4] [unittest args]

Every test runs on its own random DDS domain; every process is started here and ended by PID.
The MCAP reference-reader checks (tests/mcap/validate.mjs) are skipped, with the reason printed,
where node or tests/mcap/node_modules is missing; everything else still runs.

How a recorded pair is started (start_recorded_pair): the nodes wait for their peer, not for a
recorder, so the recorder must be matched with both before either can publish. The recorder is
started and awaited ("ready"), then the slave; once the recorder has the slave's Status
("slave_node seen": its writers and the recorder's readers are matched both ways) the slave is
frozen with SIGSTOP, the master is started and awaited the same way, and the slave is thawed.
A frozen node takes no part in discovery, so the master cannot find its peer (and publish)
before the recorder has it. See tools/teleop_record/README.md, "Starting a recorded run".
"""
import json
import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nodes  # noqa: E402
from nodes import PAPER, Workdir, free_domain, node_args, read_csv, wait_for_line  # noqa: E402

VALIDATE = os.path.join(nodes.ROOT, "tests", "mcap", "validate.mjs")
PER_TICK = ["teleop/master_state", "teleop/slave_state", "teleop/master_telemetry",
            "teleop/slave_telemetry"]
STATUS = ["teleop/master_status", "teleop/slave_status"]
COMPRESSIONS = ["none"]  # what teleop_mcap was built with, from --compressions


def reference_reader_missing():
    """Why validate.mjs cannot run here, or None."""
    if shutil.which("node") is None:
        return "node is not installed"
    modules = os.path.join(nodes.ROOT, "tests", "mcap", "node_modules")
    if not os.path.isdir(os.path.join(modules, "@mcap", "core")):
        return "tests/mcap/node_modules is missing (run tests/mcap/install.sh)"
    return None


def start_recorder(w, domain, out, extra=()):
    rec = w.start("teleop_record", ["--out", out, "--domain", str(domain), "--quiet", *extra])
    wait_for_line(rec, r"^teleop_record: ready:", 30)
    return rec


def start_recorded_pair(w, rec, domain, clock, duration, extra=(), peer_timeout=20,
                        csv=(None, None), config=PAPER):
    """Slave, then master, each matched with the recorder before the pair can find each other.
    `csv`: the nodes' own --csv files (master, slave), if wanted."""
    slave = w.start("slave_node", node_args(domain, clock, duration, csv[1], extra=extra,
                                            peer_timeout=peer_timeout, config=config))
    wait_for_line(rec, r"slave_node seen", 30, watch=[slave])
    slave.signal(signal.SIGSTOP)
    try:
        master = w.start("master_node", node_args(domain, clock, duration, csv[0], extra=extra,
                                                  peer_timeout=peer_timeout, config=config))
        wait_for_line(rec, r"master_node seen", 30, watch=[master])
    finally:
        slave.signal(signal.SIGCONT)
    return master, slave


def node_counts(proc):
    """(state, telemetry) from a node's summary line."""
    found = re.search(r"published (\d+) state, (\d+) telemetry", proc.stderr())
    assert found, proc.stderr()
    return int(found.group(1)), int(found.group(2))


def recorder_counts(rec):
    """{topic: messages} from the recorder's summary table."""
    return {t: int(n) for t, n in
            re.findall(r"^teleop_record:\s+(teleop/\w+)\s+(\d+) messages\s+\d+ bytes$",
                       rec.stderr(), re.M)}


def loss_check(rec):
    """{topic: (expected, recorded, verdict)} from the recorder's loss check."""
    return {t: (int(e), int(r), v) for t, e, r, v in
            re.findall(r"^teleop_record:\s+(teleop/\w+)\s+expected\s+(\d+) recorded\s+(\d+) "
                       r"\(session [0-9a-f]+\)\s+(ok|LOSS)$", rec.stderr(), re.M)}


def run_tool(args, timeout=120):
    return subprocess.run([nodes.BIN["teleop_record"], *args], capture_output=True, text=True,
                          timeout=timeout)


def info_counts(text):
    """{topic: messages} from `teleop_record info`."""
    return {t: int(n) for t, n in re.findall(r"^  (teleop/\w+)\s+\S+ \(omgidl\)\s+cdr\s+(\d+)",
                                             text, re.M)}


def mcap_head(path):
    """Independent of teleop::mcap: the Schema and Channel records at the start of an
    uncompressed recording and the first message of its first chunk (mcap.dev/spec)."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89MCAP0\r\n", "no MCAP magic"

    def string(b, at):
        n = struct.unpack_from("<I", b, at)[0]
        return b[at + 4:at + 4 + n], at + 4 + n

    schemas, channels, pos = {}, {}, 8
    while pos + 9 <= len(data):
        op, n = data[pos], struct.unpack_from("<Q", data, pos + 1)[0]
        c = data[pos + 9:pos + 9 + n]
        if op == 0x03:  # Schema: id, name, encoding, data
            name, at = string(c, 2)
            encoding, at = string(c, at)
            text, _ = string(c, at)
            schemas[struct.unpack_from("<H", c, 0)[0]] = (name.decode(), encoding.decode(), text)
        elif op == 0x04:  # Channel: id, schema_id, topic, message_encoding, metadata
            topic, at = string(c, 4)
            encoding, at = string(c, at)
            meta, end = {}, at + 4 + struct.unpack_from("<I", c, at)[0]
            at += 4
            while at < end:
                k, at = string(c, at)
                v, at = string(c, at)
                meta[k.decode()] = v.decode()
            channels[topic.decode()] = (struct.unpack_from("<H", c, 2)[0], encoding.decode(), meta)
        elif op == 0x06:  # Chunk: start, end, size, crc, compression, records
            at = 28 + 4 + struct.unpack_from("<I", c, 28)[0] + 8
            assert c[32:32 + struct.unpack_from("<I", c, 28)[0]] == b"", "compressed chunk"
            m = c[at + 9:at + 9 + struct.unpack_from("<Q", c, at + 1)[0]]
            assert c[at] == 0x05, "a chunk that does not start with a Message"
            return schemas, channels, m[22:]
        pos += 9 + n
    raise AssertionError(f"{path}: no chunk")


class RecorderTest(unittest.TestCase):
    def setUp(self):
        self.w = Workdir()

    def tearDown(self):
        self.w.cleanup()

    def validate(self, path, counts, recovered=False, decode_every=0):
        """validate.mjs (the MCAP reference reader) with exactly these per-topic counts; with
        decode_every, also every K-th message per topic decoded with the embedded schema by an
        independent CDR/IDL implementation (returned as result["decoded_messages"])."""
        why = reference_reader_missing()
        if why:
            print(f"\nSKIP reference-reader check of {os.path.basename(path)}: {why}")
            return None
        args = ["node", VALIDATE, path, "--expect-counts",
                ",".join(f"{t}={n}" for t, n in sorted(counts.items()))]
        if recovered:
            args.append("--recovered")
        decoded_path = self.w.file("decoded.json")
        if decode_every:
            args += ["--decode-every", str(decode_every), "--decode-out", decoded_path]
        r = subprocess.run(args, capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr + r.stdout)
        result = json.loads(r.stdout)
        if decode_every:
            with open(decoded_path) as f:
                result["decoded_messages"] = json.load(f)
        return result

    def assert_no_loss(self, rec, master, slave):
        """The recorder's loss check, and its counts against the nodes' own summaries."""
        checks = loss_check(rec)
        self.assertEqual(sorted(checks), sorted(PER_TICK), rec.stderr())
        recorded = recorder_counts(rec)
        for node, prefix in ((master, "teleop/master_"), (slave, "teleop/slave_")):
            state, telemetry = node_counts(node)
            for topic, n in ((prefix + "state", state), (prefix + "telemetry", telemetry)):
                self.assertEqual(checks[topic], (n, n, "ok"), rec.stderr())
                self.assertEqual(recorded[topic], n, rec.stderr())
        self.assertIn("loss check passed", rec.stderr())
        return recorded

    def assert_export_equals_sim(self, exported, sim):
        """The exported CSV is teleop_sim's, header and every cell; returns its (header, rows)."""
        sh, srows = read_csv(sim)
        eh, erows = read_csv(exported)
        self.assertEqual(eh, sh)
        self.assertEqual(len(erows), len(srows))
        for k, (a, b) in enumerate(zip(erows, srows)):
            if a != b:
                diff = [f"{h}: {x} != {y}" for h, x, y in zip(sh, a, b) if x != y]
                self.fail(f"export differs from teleop_sim at row {k}: {diff[:4]}")
        return eh, erows

    # -- 1: lock-step, exported CSV equals teleop_sim exactly ---------------------------------

    @nodes.shares_the_machine("lock-step: simulated time")
    def test_lockstep_recording_exports_teleop_sims_csv(self):
        dur = 5
        sim = self.w.file("sim.csv")
        r = subprocess.run([nodes.BIN["teleop_sim"], "--config", PAPER, "--duration", str(dur),
                            "--csv", sim, "--quiet"], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)

        # A node starts only once its state writer and reader have matched the peer's own
        # participant (a recorder's reader does not count), so every tick reaches the peer.
        domain = free_domain()
        out = self.w.file("lockstep.mcap")
        t0 = time.monotonic()
        rec = start_recorder(self.w, domain, out)
        master, slave = start_recorded_pair(self.w, rec, domain, "lockstep", dur, peer_timeout=5)
        for p in (master, slave):
            p.wait(120)
        for p in (master, slave):
            self.assertEqual(p.p.returncode, 0, p.stderr())
            self.assertIn(f"finished after {dur * 1000} ticks", p.stderr())
        # The recorder stops by itself: both nodes finished and everything they counted is in.
        self.assertEqual(rec.wait(60), 0, rec.stderr())
        self.assertIn("everything they published recorded", rec.stderr())
        recorded = self.assert_no_loss(rec, master, slave)
        print(f"\nlock-step {dur} s recorded in {time.monotonic() - t0:.1f} s: "
              + ", ".join(f"{t} {recorded[t]}" for t in PER_TICK))

        csv_out = self.w.file("export.csv")
        r = run_tool(["export", out, "--csv", csv_out])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("from lock-step stamps", r.stderr)
        self.assert_export_equals_sim(csv_out, sim)

        # The schema is the IDL text, the channels carry cdr and the reader QoS, a payload
        # starts with the CDR encapsulation header (little-endian CDR: 00 01 00 00).
        schemas, channels, payload = mcap_head(out)
        with open(os.path.join(nodes.ROOT, "idl", "teleop.idl"), "rb") as f:
            idl = f.read()
        self.assertEqual(sorted(n for n, _, _ in schemas.values()),
                         ["teleop::msg::MasterState", "teleop::msg::SlaveState",
                          "teleop::msg::Status", "teleop::msg::Telemetry"])
        for name, encoding, text in schemas.values():
            self.assertEqual((encoding, text), ("omgidl", idl), name)
        self.assertEqual(sorted(channels), sorted(PER_TICK + STATUS))
        for topic, (schema_id, encoding, meta) in channels.items():
            self.assertEqual(encoding, "cdr")
            self.assertEqual(schemas[schema_id][0], meta["dds_type"])
            self.assertEqual(meta["reliability"], "RELIABLE", topic)
            self.assertEqual((meta["durability"], meta["history"], meta["history_depth"]),
                             ("TRANSIENT_LOCAL", "KEEP_LAST", "16") if "status" in topic else
                             ("VOLATILE", "KEEP_LAST", "8192" if "telemetry" in topic else "4096"))
        self.assertEqual(payload[:4], b"\x00\x01\x00\x00")

        r = run_tool(["info", out])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("complete (closed by its writer", r.stdout)
        self.assertEqual(info_counts(r.stdout), recorded, r.stdout)
        for topic in PER_TICK + STATUS:
            self.assertIn(f"  {topic} ", r.stdout)
        self.assertIn("RELIABLE", r.stdout)

        result = self.validate(out, recorded)
        if result is not None:
            self.assertEqual(result["mode"], "indexed")
            self.assertEqual(result["topics"], {t: n for t, n in recorded.items() if n > 0})

    @nodes.shares_the_machine("lock-step: simulated time")
    def test_lockstep_arm_recording_exports_the_cartesian_columns(self):
        # config/arm2.yaml (MuJoCo arms, the slave on a table): telemetry carries each device's
        # end effector, so the export is teleop_sim's CSV with its Cartesian columns, and the
        # slave's tool really touches the table (Fe_ee_z) in it.
        dur = 2
        arm2 = os.path.join(nodes.ROOT, "config", "arm2.yaml")
        sim = self.w.file("arm_sim.csv")
        r = subprocess.run([nodes.BIN["teleop_sim"], "--config", arm2, "--duration", str(dur),
                            "--csv", sim, "--quiet"], capture_output=True, text=True, timeout=120)
        if "needs a build with MuJoCo" in r.stderr:
            self.skipTest("built without MuJoCo")
        self.assertEqual(r.returncode, 0, r.stderr)
        domain = free_domain()
        out = self.w.file("arm.mcap")
        rec = start_recorder(self.w, domain, out)
        master, slave = start_recorded_pair(self.w, rec, domain, "lockstep", dur, peer_timeout=5,
                                            config=arm2)
        for p in (master, slave):
            self.assertEqual(p.wait(120), 0, p.stderr())
        self.assertEqual(rec.wait(60), 0, rec.stderr())
        self.assert_no_loss(rec, master, slave)
        csv_out = self.w.file("arm_export.csv")
        r = run_tool(["export", out, "--csv", csv_out])
        self.assertEqual(r.returncode, 0, r.stderr)
        eh, erows = self.assert_export_equals_sim(csv_out, sim)
        for c in ("xm_ee_x", "Fh_ee_x", "xs_ee_z", "Fe_ee_z"):
            self.assertIn(c, eh)
        fz = [float(row[eh.index("Fe_ee_z")]) for row in erows]
        self.assertGreater(max(abs(f) for f in fz), 1.0,
                           "the slave's tool never touched the table")

    # -- 1b: --wait-for-recorder: the nodes hold tick 0 until a recorder reads them ------------

    @nodes.shares_the_machine("lock-step: simulated time")
    def test_wait_for_recorder_holds_the_start_until_a_recorder_is_there(self):
        # Without a recorder the pair finds itself but never starts, and says why.
        domain = free_domain()
        wait = ["--wait-for-recorder"]
        pair = [self.w.start(n, node_args(domain, "lockstep", 2, extra=wait, peer_timeout=3))
                for n in ("slave_node", "master_node")]
        for p in pair:
            self.assertEqual(p.wait(60), 1, p.stderr())
            self.assertRegex(p.stderr(), r"--wait-for-recorder: no teleop_record found on DDS "
                                         r"domain \d+ within 3 s")
            self.assertNotIn("finished after", p.stderr())
        # Nodes first, the recorder a second later, no freezing: everything from tick 0 is in.
        domain = free_domain()
        out = self.w.file("waited.mcap")
        slave = self.w.start("slave_node", node_args(domain, "lockstep", 2, extra=wait))
        master = self.w.start("master_node", node_args(domain, "lockstep", 2, extra=wait))
        time.sleep(1.0)
        self.assertIsNone(master.p.poll(), master.stderr())
        rec = start_recorder(self.w, domain, out)
        for p in (master, slave):
            self.assertEqual(p.wait(60), 0, p.stderr())
            self.assertIn("finished after 2000 ticks", p.stderr())
        self.assertEqual(rec.wait(60), 0, rec.stderr())
        recorded = self.assert_no_loss(rec, master, slave)
        for topic in PER_TICK:
            self.assertEqual(recorded[topic], 2000, topic)

    # -- 1c: lock-step waits for a recorder that falls behind --------------------------------

    def start_recording_lockstep_pair(self, name, dur):
        """A recorder, then a lock-step pair with --wait-for-recorder; returns (rec, master,
        slave) once the first chunks are on disk (2 MB): the pair is running."""
        domain = free_domain()
        out = self.w.file(name)
        rec = start_recorder(self.w, domain, out)
        wait = ["--wait-for-recorder"]
        slave = self.w.start("slave_node", node_args(domain, "lockstep", dur, extra=wait))
        master = self.w.start("master_node", node_args(domain, "lockstep", dur, extra=wait))
        deadline = time.monotonic() + 60
        while not os.path.exists(out) or os.path.getsize(out) < 2_000_000:
            self.assertLess(time.monotonic(), deadline, rec.stderr())
            for p in (master, slave, rec):
                self.assertIsNone(p.p.poll(), p.stderr())
            time.sleep(0.005)
        return rec, master, slave

    @nodes.shares_the_machine("lock-step: simulated time")
    def test_paused_recorder_holds_lockstep_back_and_loses_nothing(self):
        # Lock-step publishes in batches through KEEP_ALL writers, and the recorder's batch
        # listeners wait for room: a recorder that stops reading stops the pair, which then
        # goes on and loses nothing. 300 s simulated runs in about 3-5 s here; the writers'
        # and the recorder's histories and queues hold at most about 68 000 ticks (2112
        # telemetry batches of 32), so a pair that did not wait would be done long before the
        # recorder is thawed.
        dur = 300
        rec, master, slave = self.start_recording_lockstep_pair("paused.mcap", dur)
        rec.signal(signal.SIGSTOP)
        try:
            time.sleep(3.0)
            for p in (master, slave):
                # Not done with its ticks (its summary comes before the wait for acks at exit).
                self.assertNotIn("finished after", p.stderr(), f"{p.name} did not wait")
                self.assertIsNone(p.p.poll(), p.stderr())
        finally:
            rec.signal(signal.SIGCONT)
        for p in (master, slave):
            self.assertEqual(p.wait(60), 0, p.stderr())
            self.assertIn(f"finished after {dur * 1000} ticks", p.stderr())
            self.assertNotIn("dropped by full queues", p.stderr())
        self.assertEqual(rec.wait(60), 0, rec.stderr())
        recorded = self.assert_no_loss(rec, master, slave)
        for topic in PER_TICK:
            self.assertEqual(recorded[topic], dur * 1000, topic)

    def test_a_recorder_behind_at_the_end_still_gets_everything(self):
        # The nodes' last act is to wait for their readers' acknowledgements. A recorder more
        # than 2 s behind when the pair ends (8 recorded pairs on 2 vCPUs were) lost the rest
        # with the writers (2 s per writer, 4.5 s in all); told to wait for a recorder, a node
        # waits up to 8 s. A 2 s real-time pair, the recorder stopped 1.5 s in (the pair is
        # running: it waited for the recorder) until 5 s after the pair's end. Its lease is made
        # 30 s, so that the nodes do not drop it meanwhile (with its own 5 s they would, and
        # the wait ends); the writers' histories hold the whole run.
        with open(os.path.join(nodes.ROOT, "tools", "teleop_record", "recorder_loopback.xml")) as f:
            xml = f.read()
        long_lease = xml.replace("<leaseDuration><sec>5</sec>", "<leaseDuration><sec>30</sec>")
        self.assertNotEqual(long_lease, xml)
        profile = self.w.file("recorder_long_lease.xml")
        with open(profile, "w") as f:
            f.write(long_lease)
        domain = free_domain()
        out = self.w.file("late_acks.mcap")
        rec = start_recorder(self.w, domain, out, extra=[
            "--dds-profile", profile, "--participant-profile", "teleop_record_participant",
            "--dds-qos", os.path.join(nodes.ROOT, "config", "fastdds", "qos.xml")])
        master, slave = start_recorded_pair(self.w, rec, domain, "realtime", 2, peer_timeout=10,
                                            extra=["--wait-for-recorder"])
        time.sleep(1.5)
        rec.signal(signal.SIGSTOP)
        try:
            for p in (master, slave):
                wait_for_line(p, r"finished after 2000 ticks", 20)
            time.sleep(5.0)
        finally:
            rec.signal(signal.SIGCONT)
        for p in (master, slave):
            self.assertEqual(p.wait(30), 0, p.stderr())
            acks = float(re.search(r"acknowledgements ([0-9.]+)", p.stderr()).group(1))
            self.assertGreater(acks, 4.6, p.stderr())  # it waited for the stopped recorder
        self.assertEqual(rec.wait(60), 0, rec.stderr())
        recorded = self.assert_no_loss(rec, master, slave)
        for topic in PER_TICK:
            self.assertEqual(recorded[topic], 2000, topic)

    @nodes.shares_the_machine("lock-step; a 17 s bound on 2-4 s of work and a 5 s lease")
    def test_killed_recorder_holds_lockstep_back_for_its_lease_only(self):
        # The KEEP_ALL batch writers wait for the killed recorder's reader until its participant
        # is declared gone: recorder_loopback.xml's 5 s lease (Fast DDS's default, 20 s, held
        # the pair for 19 s). Then the pair finishes as if nothing had happened. 200 s simulated
        # is more than the histories and queues hold (about 68 000 ticks), so the pair must wait.
        dur = 200
        rec, master, slave = self.start_recording_lockstep_pair("killed_lockstep.mcap", dur)
        rec.signal(signal.SIGKILL)
        self.assertEqual(rec.wait(10), -signal.SIGKILL)
        for p in (master, slave):
            self.assertEqual(p.wait(60), 0, p.stderr())
            found = re.search(rf"finished after {dur * 1000} ticks \(\S+ s simulated, (\S+) s wall",
                              p.stderr())
            self.assertTrue(found, p.stderr())
            # 2-4 s of work plus the 5 s lease; 20 s or more with a 20 s lease.
            self.assertLess(float(found.group(1)), 17.0, p.stderr())
            self.assertIn(" 0 lost, 0 rejected", p.stderr())

    @nodes.shares_the_machine("lock-step: simulated time")
    def test_stuck_recorder_ends_lockstep_with_the_cause_named(self):
        # A recorder that stays alive but stops taking samples (its file is a FIFO nobody
        # drains, like a hung disk) never acknowledges, and its lease never runs out: the
        # KEEP_ALL writers refuse, each node stalls, and after --peer-timeout both end with
        # exit 1 and a line that names the reader, not just "lost the peer".
        out = self.w.file("stuck.mcap")
        os.mkfifo(out)
        drain = os.open(out, os.O_RDONLY | os.O_NONBLOCK)  # opened, never read
        try:
            domain = free_domain()
            rec = start_recorder(self.w, domain, out)
            args = ["--wait-for-recorder"]
            slave = self.w.start("slave_node", node_args(domain, "lockstep", 300, extra=args,
                                                         peer_timeout=3))
            master = self.w.start("master_node", node_args(domain, "lockstep", 300, extra=args,
                                                           peer_timeout=3))
            deadline = time.monotonic() + 60
            while not all("aborted after" in p.stderr() for p in (master, slave)):
                self.assertLess(time.monotonic(), deadline,
                                master.stderr() + slave.stderr() + rec.stderr())
                for p in (master, slave):
                    self.assertIsNone(p.p.poll(), p.stderr())
                time.sleep(0.05)
            rec.signal(signal.SIGKILL)  # only now: the nodes' shutdown then has no stuck reader
            for p in (master, slave):
                self.assertEqual(p.wait(60), 1, p.stderr())
            # A node whose own writes were refused names the reader; its peer, starved by it,
            # may only know that the samples stopped (and says so).
            cause = (r"teleop/(master|slave)_(state|telemetry)_batch does not acknowledge "
                     r"\(a stuck recorder or tool\?\)")
            named = [p for p in (master, slave) if re.search(cause, p.stderr())]
            self.assertTrue(named, master.stderr() + slave.stderr())
            for p in (master, slave):
                if p not in named:
                    self.assertRegex(p.stderr(), r"lost (master|slave)_node: no sample for its tick")
        finally:
            os.close(drain)

    # -- 2: real time at 1 kHz, nothing lost --------------------------------------------------

    def test_realtime_1khz_recording_loses_nothing(self):
        dur = 10  # 10000 ticks of each per-tick topic: the loss check at the full rate
        compression = "zstd" if "zstd" in COMPRESSIONS else COMPRESSIONS[-1]
        domain = free_domain()
        out = self.w.file("realtime.mcap")
        rec = start_recorder(self.w, domain, out, ["--compression", compression])
        node_csv = (self.w.file("master.csv"), self.w.file("slave.csv"))
        master, slave = start_recorded_pair(self.w, rec, domain, "realtime", dur, csv=node_csv)
        for p in (master, slave):
            self.assertEqual(p.wait(dur + 60), 0, p.stderr())
            self.assertIn(f"finished after {dur * 1000} ticks", p.stderr())
        self.assertEqual(rec.wait(60), 0, rec.stderr())
        recorded = self.assert_no_loss(rec, master, slave)
        for topic in PER_TICK:
            self.assertEqual(recorded[topic], dur * 1000, rec.stderr())
        print(f"\nreal time {dur} s at 1 kHz ({compression}): loss check "
              + ", ".join(f"{t} expected {e} recorded {r}"
                          for t, (e, r, _) in sorted(loss_check(rec).items())))
        # The export equals the nodes' own CSVs merged on the tick by scripts/merge_node_csv.py
        # (the same values, the period inferred from the real-time stamps).
        merged, exported = self.w.file("merged.csv"), self.w.file("export.csv")
        merge = os.path.join(nodes.ROOT, "scripts", "merge_node_csv.py")
        r = subprocess.run([sys.executable, merge, *node_csv, "--out", merged],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        r = run_tool(["export", out, "--csv", exported])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("period 0.001 s from real-time stamps", r.stderr)
        with open(merged) as f, open(exported) as g:
            a, b = f.read().splitlines(), g.read().splitlines()
        self.assertEqual(len(b), dur * 1000 + 1)
        self.assertEqual(len(a), len(b))
        bad = next((k for k, (x, y) in enumerate(zip(a, b)) if x != y), None)
        self.assertIsNone(bad, bad is not None and f"line {bad}: {a[bad]} != {b[bad]} (export)")
        result = self.validate(out, recorded, decode_every=1000)
        if result is not None:
            self.assertEqual(result["compression"], ["" if compression == "none" else compression])
            self.assertEqual(result["decoded"], sum(recorded.values()))
            self.assert_decoded_equals_node_csvs(result["decoded_messages"], node_csv, dur)

    def assert_decoded_equals_node_csvs(self, decoded, node_csv, dur):
        """Messages decoded by the independent reader hold exactly what each node logged in its
        own CSV at that tick (telemetry), and the estimates it sent (state)."""
        fields = {"true_position_m": ("xm", "xs"), "position_hat_m": ("xm_hat", "xs_hat"),
                  "true_velocity_m_per_s": ("vm", "vs"),
                  "velocity_hat_m_per_s": ("vm_hat", "vs_hat"),
                  "true_force_N": ("Fh", "Fe"), "force_hat_N": ("Fh_hat", "Fe_hat"),
                  "command_N": ("um", "us")}
        for side, (prefix, path) in enumerate((("master", node_csv[0]), ("slave", node_csv[1]))):
            header, rows = read_csv(path)
            by_tick = {int(r[header.index("tick")]): r for r in rows}
            col = lambda r, name: float(r[header.index(name)])  # noqa: E731
            telemetry = decoded[f"teleop/{prefix}_telemetry"]
            self.assertEqual([int(m["seq"]) for m in telemetry], list(range(0, dur * 1000, 1000)))
            for m in telemetry:
                row = by_tick[int(m["seq"])]
                self.assertEqual(m["role"], side)
                self.assertEqual(m["axes"], 1)
                for field, names in fields.items():
                    self.assertEqual(m[field][0], col(row, names[side]), f"{prefix} {field}")
                if side == 1:
                    self.assertEqual(m["sliding_variable"][0], col(row, "s_hat"))
                self.assertEqual(int(m["stamp_ns"]), int(row[header.index("stamp_ns")]))
            state = decoded[f"teleop/{prefix}_state"]
            self.assertEqual(len(state), dur)
            for m in state:
                row = by_tick[int(m["seq"])]
                self.assertEqual(m["position_hat_m"][0], col(row, ("xm_hat", "xs_hat")[side]))
                self.assertEqual(int(m["stamp_ns"]), int(row[header.index("stamp_ns")]))

    # -- 3: a killed recorder leaves a readable file ------------------------------------------

    def test_killed_recording_is_recovered(self):
        domain = free_domain()
        out = self.w.file("killed.mcap")
        rec = start_recorder(self.w, domain, out, ["--flush-interval", "0.5"])
        master, slave = start_recorded_pair(self.w, rec, domain, "realtime", 30)
        # Until the recorder has received about 3 s of ticks (each about 3.2 kB recorded: two
        # states and two telemetry samples of 1 kB), then SIGKILL mid-chunk.
        deadline = time.monotonic() + 30
        while os.path.getsize(out) < 8_500_000 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.3)
        rec.signal(signal.SIGKILL)
        self.assertEqual(rec.wait(10), -signal.SIGKILL)
        for p in (master, slave):
            p.signal(signal.SIGINT)
        for p in (master, slave):
            self.assertEqual(p.wait(30), 0, p.stderr())
        with open(out, "rb") as f:
            data = f.read()
        self.assertNotEqual(data[-8:], b"\x89MCAP0\r\n", "the killed recording has a footer")

        r = run_tool(["info", out])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("recovered (not closed by its writer", r.stdout)
        counts = info_counts(r.stdout)
        self.assertEqual(sorted(counts), sorted(PER_TICK + STATUS), r.stdout)
        for topic in PER_TICK:  # about 3 s of 1 kHz samples, up to the last complete chunk
            self.assertGreater(counts[topic], 2000, r.stdout)
        total = int(re.search(r"^messages\s+(\d+)", r.stdout, re.M).group(1))
        self.assertEqual(total, sum(counts.values()))
        # Every message of the complete chunks: what teleop_record's Reader found is exactly
        # what the reference TypeScript reader finds scanning the truncated file.
        result = self.validate(out, counts, recovered=True)
        if result is not None:
            self.assertEqual(result["mode"], "recovered")
            self.assertFalse(result["data_end"])
            self.assertEqual(result["messages"], total)
        csv_out = self.w.file("killed.csv")
        r = run_tool(["export", out, "--csv", csv_out])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("(recovered)", r.stderr)
        self.assertGreater(len(read_csv(csv_out)[1]), 2000)
        print(f"\nkilled after {len(data)} bytes: recovered {total} messages "
              + ", ".join(f"{t} {counts[t]}" for t in PER_TICK))

    # -- 4: bad input for export and info -----------------------------------------------------

    @nodes.shares_the_machine("file checks and an empty recording")
    def test_bad_input_gives_one_line_and_exit_2(self):
        good = self.w.file("empty_recording.mcap")
        rec = self.w.start("teleop_record", ["--out", good, "--domain", str(free_domain()),
                                             "--duration", "0.3", "--quiet"])
        self.assertEqual(rec.wait(30), 0, rec.stderr())
        r = run_tool(["info", good])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("messages  0", r.stdout)
        text = self.w.file("notes.txt")
        with open(text, "w") as f:
            f.write("t,xm\n0,1\n")
        header = self.w.file("truncated_header.mcap")
        with open(good, "rb") as f, open(header, "wb") as g:
            g.write(f.read(12))  # the magic and 4 bytes of the Header record
        empty = self.w.file("empty.mcap")
        open(empty, "w").close()
        claim = self.w.file("claim.mcap")  # 97 bytes: a chunk claiming 4.2 GB for 23 bytes
        with open(claim, "wb") as f:
            f.write(b"\x89MCAP0\r\n" + struct.pack("<BQII", 1, 8, 0, 0)
                    + struct.pack("<BQQQQIIQ", 6, 63, 0, 0, 4200000000, 0, 0, 23) + bytes(23))
        fifo = self.w.file("fifo.mcap")
        os.mkfifo(fifo)
        cases = {"missing file": (self.w.file("none.mcap"), "cannot open"),
                 "text file": (text, "not an MCAP file"),
                 "truncated header": (header, "truncated inside the Header"),
                 "empty file": (empty, "empty file"),
                 "4.2 GB claim in 97 bytes": (claim, "claims 4200000000 uncompressed bytes"),
                 "FIFO": (fifo, "is a FIFO, not a regular file"),
                 "no telemetry": (good, "no teleop/master_telemetry messages")}
        for name, (path, word) in cases.items():
            for cmd in (["info", path], ["export", path, "--csv", self.w.file("x.csv")]):
                if name == "no telemetry" and cmd[0] == "info":
                    continue
                with self.subTest(name, command=cmd[0]):
                    r = run_tool(cmd, timeout=30)
                    self.assertEqual(r.returncode, 2, r.stderr)
                    lines = r.stderr.strip().splitlines()
                    self.assertEqual(len(lines), 1, r.stderr)
                    self.assertIn(word, lines[0])
                    self.assertIn(os.path.basename(path), lines[0])
        for args, word in ((["--domain", "3"], "--out"), (["info"], "file"),
                           (["--out", good, "--compression", "gzip"], "--compression")):
            with self.subTest(args=args):
                r = run_tool(args, timeout=30)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                self.assertIn(word, r.stderr)


def compressions(args):
    COMPRESSIONS[:] = [c for c in args.compressions.split(",") if c] or ["none"]


if __name__ == "__main__":
    nodes.main(lambda p: p.add_argument("--compressions", default="none"), compressions,
               verbosity=2)
