#!/usr/bin/python3
"""Two network namespaces joined by a veth pair (scripts/netns_two_hosts.sh): master in one,
slave in the other, discovery through initial peers on the LAN profile. Exit 77 (skipped, with
the reason printed) where namespaces cannot be made.

Usage: test_two_hosts.py --bin-dir BUILD_DIR
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from nodes import PAPER, ROOT, read_csv  # noqa: E402

SKIP = 77


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin-dir", required=True)
    a = ap.parse_args()
    script = os.path.join(ROOT, "scripts", "netns_two_hosts.sh")
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        for clock in ("lockstep", "realtime"):
            out = os.path.join(tmp, clock)
            r = subprocess.run([script, "--build", a.bin_dir, "--out", out, "--clock", clock,
                                "--duration", "3"], capture_output=True, text=True, timeout=240)
            if r.returncode == SKIP:
                print(r.stderr.strip())
                return SKIP
            if r.returncode != 0:
                failures.append(f"{clock}: exit {r.returncode}\n{r.stdout}{r.stderr}")
                continue
            for side in ("master", "slave"):
                log = open(os.path.join(out, f"{side}.log")).read()
                if "finished after 3000 ticks" not in log:
                    failures.append(f"{clock} {side}: did not finish:\n{log}")
            # Discovery can only have gone through the initial peer: the profiles name the
            # namespaces' addresses and nothing else.
            for side in ("master", "slave"):
                xml = re.sub(r"<!--.*?-->", "", open(os.path.join(out, f"lan-{side}.xml")).read(),
                             flags=re.S)
                if "127.0.0.1" in xml or "192.0.2." in xml or "<initialPeersList>" not in xml:
                    failures.append(f"{side}: unexpected profile")
            if clock == "lockstep":
                # Across the "network" the lock-step pair is still exactly the in-process run.
                sim = os.path.join(tmp, "sim.csv")
                subprocess.run([os.path.join(a.bin_dir, "tools", "teleop_sim", "teleop_sim"),
                                "--config", PAPER, "--duration", "3", "--csv", sim, "--quiet"],
                               check=True, timeout=60)
                sh, srows = read_csv(sim)
                for side in ("master", "slave"):
                    h, rows = read_csv(os.path.join(out, f"{side}.csv"))
                    shared = [c for c in h if c in sh]
                    idx = [sh.index(c) for c in shared]
                    bad = sum(1 for x, y in zip(rows, srows)
                              if x[:len(shared)] != [y[i] for i in idx])
                    if bad or len(rows) != len(srows):
                        failures.append(f"lockstep {side}: {bad} rows differ from teleop_sim")
    for f in failures:
        print("FAIL:", f)
    print(f"two hosts: {'FAILED' if failures else 'passed'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
