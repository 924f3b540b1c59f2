#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""The stiff-contact benchmark (docs/stiff_contact.md): teleop_sim on config/stiff_wall.yaml
over wall stiffness x delay each way x link x scheme, with only those changed by --set, each
cell measured by scripts/contact_metrics.py.

Usage::

    bench_contact.py [--binary build/tools/teleop_sim/teleop_sim] [--config FILE]
                     [--out DIR] [--stiffness 150,1000,5000,20000] [--delay 0.01,0.05,0.25]
                     [--links constant,varying,lossy]
                     [--schemes paper,passivity,contact,contact+passivity,contact+tank,wave,
                                wave_contact]

A scheme is a `scheme` value with flags: ``+passivity`` switches the passivity controllers on,
``+reflection`` energy reflection (``contact+passivity+reflection``), ``+tank`` the controllers
with the energy tank (``contact+tank``: config/stiff_wall.yaml's own). A cell's bounds include
the channel's energy (never below -1 mJ).

Links: ``constant`` (the delay alone), ``varying`` (config/links/wan_varying.csv added to it:
0-180 ms more, slowly varying), ``lossy`` (5 % Gilbert-Elliott loss in bursts of 5.3 samples).
The rendered-force bound applies to the constant link at 0.01 and 0.05 s only.

Writes DIR/contact_bench.json (every cell's metrics), DIR/contact_bench.md (the table that
BENCHMARKS.md quotes) and DIR/contact_bench.png (a heat map per scheme: separate contacts per
press and out-of-contact time), and prints the table. Deterministic: the same build gives the
same table.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import contact_metrics  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WALL_M = 0.1
SLAVE_KG = 5.0
ENERGY_BOUND_J = 0.001  # the channel's energy never below -1 mJ
LINKS = {
    "constant": [],
    "varying": ["link.delay_trace=links/wan_varying.csv"],
    "lossy": ["link.loss={model: gilbert_elliott, p_good_to_bad: 0.01, p_bad_to_good: 0.19, "
              "loss_good: 0, loss_bad: 1}"],
}


def floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x]


def run_cell(binary, config, directory, scheme, stiffness, delay_s, link, extra):
    # "X+passivity": scheme X with the passivity controller at both ports; "+reflection" adds
    # energy reflection to it.
    name, *flags = scheme.split("+")
    unknown = set(flags) - {"passivity", "reflection", "tank"}
    if unknown:
        raise SystemExit(f"bench_contact: unknown scheme flag(s) {sorted(unknown)} in '{scheme}'")
    # The config's own passivity block is overridden by the scheme's: the controllers on
    # under `passivity` or a flag, the tank only with its flag.
    controller = name == "passivity" or "passivity" in flags or "tank" in flags
    switches = [f"scheme={name}", f"passivity.controller={str(controller).lower()}",
                f"passivity.tank={str('tank' in flags).lower()}"]
    if "reflection" in flags:
        switches.append("passivity.energy_reflection=true")
    try:
        # The wave's reference is its own: presses and tracking against the delayed master.
        m = contact_metrics.run_cell(binary, config, directory, stiffness, delay_s,
                                     [*switches, *LINKS[link], *extra], WALL_M, SLAVE_KG,
                                     against_master=name in ("wave", "wave_contact"))
    except RuntimeError as e:
        raise SystemExit(f"bench_contact: {e}") from e
    bound = 0.25 if delay_s <= 0.05 and link == "constant" else None
    m["violations"] = contact_metrics.violations(m, bound, ENERGY_BOUND_J)
    return m


def summary(m: dict) -> dict:
    presses = [p for p in m["presses"] if p.get("touched")]

    def worst(key, default=0.0):
        vals = [p[key] for p in presses if p.get(key) is not None]
        return max(vals) if vals else default

    return {
        "contacts": worst("contacts", 0),
        "out_pct": 100.0 * worst("out_of_contact"),
        "gap_ms": 1000.0 * worst("longest_gap_s"),
        "impact": worst("impact_ratio"),
        "sustained": worst("sustained_ratio"),
        "pen_mm": 1000.0 * m["penetration_m"],
        "track_mm": 1000.0 * (m["tracking_rms_m"] or 0.0),
        "refl_pct": 100.0 * worst("reflection_error"),
        "chatter": m["chatter_N_per_s"],
        "energy_mJ": 1000.0 * (m["least_energy_J"] or 0.0),
        "channel_mJ": 1000.0 * (m["channel_energy_J"] or 0.0),
        "ok": not m["violations"],
    }


def table(cells: list[dict]) -> str:
    head = ("| scheme | link | wall N/m | delay s | contacts/press | out of contact % "
            "| longest gap ms | impact / elastic | peak / 200 ms avg | penetration mm "
            "| tracking mm RMS | rendered vs true % RMS | chatter N/s | least port energy mJ "
            "| channel energy mJ | bounds |")
    lines = [head, "|" + "---|" * 16]
    for c in cells:
        s = c["summary"]
        # The rendered force is compared for the constant link only (the delay it is lined up
        # with is the constant one).
        refl = f"{s['refl_pct']:.0f}" if c["link"] == "constant" else "-"
        lines.append(
            f"| {c['scheme']} | {c['link']} | {c['stiffness']:g} | {c['delay_s']:g} "
            f"| {s['contacts']} | {s['out_pct']:.1f} | {s['gap_ms']:.0f} | {s['impact']:.2f} "
            f"| {s['sustained']:.2f} | {s['pen_mm']:.1f} | {s['track_mm']:.2f} | {refl} "
            f"| {s['chatter']:.0f} | {s['energy_mJ']:.1f} | {s['channel_mJ']:.1f} "
            f"| {'met' if s['ok'] else 'missed'} |")
    return "\n".join(lines)


def heat_map(cells, schemes, links, stiffnesses, delays, path):
    """Contacts per press, one panel per link (rows) and scheme (columns)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(len(links), len(schemes),
                             figsize=(4.0 * len(schemes), 3.0 * len(links)), squeeze=False)
    for i, link in enumerate(links):
        for j, scheme in enumerate(schemes):
            grid = np.zeros((len(stiffnesses), len(delays)))
            out = np.zeros_like(grid)
            for c in cells:
                if c["scheme"] == scheme and c["link"] == link:
                    at = (stiffnesses.index(c["stiffness"]), delays.index(c["delay_s"]))
                    grid[at] = c["summary"]["contacts"]
                    out[at] = c["summary"]["out_pct"]
            ax = axes[i][j]
            # A press the slave never touched in is grey (not green: it felt nothing).
            cmap = matplotlib.colormaps["RdYlGn_r"].copy()
            cmap.set_bad("lightgrey")
            im = ax.imshow(np.ma.masked_where(grid == 0, grid), cmap=cmap, vmin=1, vmax=8,
                           origin="lower")
            for a in range(len(stiffnesses)):
                for b in range(len(delays)):
                    text = ("no\ntouch" if grid[a, b] == 0 else
                            f"{grid[a, b]:.0f}\n{out[a, b]:.0f} %")
                    ax.text(b, a, text, ha="center", va="center", fontsize=8)
            ax.set_xticks(range(len(delays)), [f"{d:g}" for d in delays])
            ax.set_yticks(range(len(stiffnesses)), [f"{k:g}" for k in stiffnesses])
            ax.set_xlabel("delay each way [s]")
            ax.set_ylabel("wall [N/m]")
            ax.set_title(f"{scheme}, {link} link", fontsize=10)
            fig.colorbar(im, ax=ax, shrink=0.8, label="contacts per press")
    fig.suptitle("contacts per press (and % of the press out of contact)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "tools", "teleop_sim",
                                                     "teleop_sim"))
    ap.add_argument("--config", default=os.path.join(ROOT, "config", "stiff_wall.yaml"))
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench_contact"))
    ap.add_argument("--stiffness", type=floats, default=[150, 1000, 5000, 20000])
    ap.add_argument("--delay", type=floats, default=[0.01, 0.05, 0.25])
    ap.add_argument("--links", default="constant,varying,lossy")
    ap.add_argument("--schemes",
                    default="paper,passivity,contact,contact+passivity,contact+tank,wave,wave_contact",
                    help="schemes; X+passivity is X with the passivity controller on")
    ap.add_argument("--set", action="append", default=[], help="another override for every cell")
    a = ap.parse_args(argv)
    if not os.access(a.binary, os.X_OK):
        ap.error(f"--binary {a.binary}: not an executable (build first)")
    schemes = [s for s in a.schemes.split(",") if s]
    links = [x for x in a.links.split(",") if x]
    for x in links:
        if x not in LINKS:
            ap.error(f"--links: unknown link '{x}' (known: {', '.join(LINKS)})")
    os.makedirs(a.out, exist_ok=True)
    cells = []
    with tempfile.TemporaryDirectory() as tmp:
        for scheme in schemes:
            for link in links:
                for k in a.stiffness:
                    for d in a.delay:
                        m = run_cell(a.binary, a.config, tmp, scheme, k, d, link, a.set)
                        cells.append({"scheme": scheme, "link": link, "stiffness": k,
                                      "delay_s": d, "metrics": m, "summary": summary(m)})
    with open(os.path.join(a.out, "contact_bench.json"), "w", encoding="utf-8") as f:
        json.dump(cells, f, indent=1)
    text = table(cells)
    with open(os.path.join(a.out, "contact_bench.md"), "w", encoding="utf-8") as f:
        f.write(text + "\n")
    heat_map(cells, schemes, links, a.stiffness, a.delay,
             os.path.join(a.out, "contact_bench.png"))
    print(text)
    print(f"bench_contact: {len(cells)} cells -> {a.out}/contact_bench.{{json,md,png}}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
