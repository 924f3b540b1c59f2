#!/usr/bin/python3
"""--dds-naming ros2 (docs/interop.md, "ROS 2"), checked without ROS 2 (none on this machine):
Cyclone DDS programs built by Cyclone's idlc from ros2/teleop_msgs_dds.idl, the IDL rosidl's
rules make of ros2/teleop_msgs/msg/*.msg, are on the wire what a ROS 2 node on rmw_cyclonedds
is: the types teleop_msgs::msg::dds_::*_, the topics rt/teleop/*, the default partition.

ReadPairRos2: cyclone_ros2_reader reads a real-time ROS 2-named pair; every sample equals the
node CSVs (as test_cyclone.py's ReadPair does for native naming); teleop_record --dds-naming ros2
records the same run, loses nothing, and writes ROS 2 channels (/teleop/..., ros2msg schemas).
FakeMasterRos2: cyclone_ros2_master plays the master to a real slave_node whose config says
dds_naming: ros2; the slave starts from the handshake and tracks it.
Mismatch: a native master and a ROS 2 slave never pair: both report no peer and exit 1.
BadInput: a pair that cannot be a ROS 2 namespace, an unknown naming: one line, exit 2.

Usage: test_ros2.py --bin-dir BUILD_DIR [--cyclone-ros2-reader EXE --cyclone-ros2-master EXE]
Exits 77 (skipped) when the Cyclone programs were not built (CycloneDDS not installed).
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "integration"))
from nodes import free_domain, node_args  # noqa: E402
from test_cyclone import (CycloneCase, assert_bad_input, fake_master, read_pair,  # noqa: E402
                          run_tests)

ROS2 = ["--dds-naming", "ros2"]


class ReadPairRos2(CycloneCase):
    def test_ros2_reader_gets_the_node_csvs_and_the_recorder_records_ros2_channels(self):
        read_pair(self, "cyclone_ros2_reader", ROS2)


class FakeMasterRos2(CycloneCase):
    def test_ros2_cyclone_master_drives_a_slave_configured_for_ros2(self):
        # The config key, not the option: --set dds_naming=ros2 is the YAML's `dds_naming`.
        fake_master(self, "cyclone_ros2_master", ["--set", "dds_naming=ros2"])


class Mismatch(CycloneCase):
    def test_native_master_and_ros2_slave_are_a_missing_peer(self):
        domain = free_domain()
        slave = self.w.start("slave_node", node_args(domain, "realtime", 2, peer_timeout=3,
                                                     extra=ROS2))
        master = self.w.start("master_node", node_args(domain, "realtime", 2, peer_timeout=3))
        for proc, peer in ((master, "slave_node"), (slave, "master_node")):
            self.assertEqual(proc.wait(30), 1, proc.stderr())
            self.assertIn(f"no {peer} found", proc.stderr())
            self.assertIn("--dds-naming", proc.stderr())


class BadInput(CycloneCase):
    def test_bad_naming_or_ros2_pair_gives_one_line_and_exit_2(self):
        def node(extra):
            return node_args(free_domain(), "realtime", 1, peer_timeout=1, extra=extra)
        assert_bad_input(self, [
            ("master_node", node(ROS2 + ["--pair", "left-arm"]), "cannot be a ROS 2 namespace"),
            ("slave_node", node(ROS2 + ["--pair", "2arms"]), "cannot be a ROS 2 namespace"),
            ("master_node", node(["--dds-naming", "ros1"]), "--dds-naming"),
            ("slave_node", node(["--set", "dds_naming=dds"]), "dds_naming"),
            ("cyclone_ros2_reader", ["--pair", "a-b", "--out", "."], "ROS 2 namespace"),
        ])


if __name__ == "__main__":
    sys.exit(run_tests({"--cyclone-ros2-reader": "cyclone_ros2_reader",
                        "--cyclone-ros2-master": "cyclone_ros2_master"}))
