#!/usr/bin/env python3
"""The paper's figure 9 from Python: steady-state pressure-flow curves of the G78 pump.

Builds the geometry table from the CAD files in memory, sweeps the operating file's speeds and
delivery pressures on all cores, and plots delivery flow against delivery pressure, one curve
per speed, with the volumetric efficiency on a second panel.

    PYTHONPATH=build/python python3 examples/python/figure9.py -o out/python
    (after cmake --install, plain python3 finds the module)

Writes figure9.svg, figure9.png and figure9.json (the sweep's summaries) to the output folder.
--quick: two speeds, three pressures, a coarser table (the test suite runs it so).
"""

import argparse
import json
import os
import pathlib
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import gerosim  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default=ROOT / "meshes" / "g78" / "g78.toml", help="geometry case file")
    parser.add_argument("--operating", default=ROOT / "meshes" / "g78" / "g78_operating.toml", help="operating file")
    parser.add_argument("-o", "--output", default="out/python", help="output folder")
    parser.add_argument("--quick", action="store_true", help="a small sweep on a coarse table")
    args = parser.parse_args()
    out = pathlib.Path(args.output)
    out.mkdir(parents=True, exist_ok=True)

    def progress(done, total):
        print(f"\rtable: {100 * done // total:3d} %", end="", file=sys.stderr, flush=True)

    with warnings.catch_warnings(record=True) as found:
        warnings.simplefilter("always")
        table = gerosim.build_table(args.case, angle_steps=360 if args.quick else None, progress=progress)
    print(file=sys.stderr)
    for w in found:
        print(f"warning: {w.message}", file=sys.stderr)

    speeds = [1000.0, 2000.0] if args.quick else None  # None: the operating file's [sweep]
    pressures = [1.0, 5.0, 10.0] if args.quick else None
    rows = gerosim.sweep(table, args.operating, speeds_rpm=speeds, delivery_pressures_bar=pressures)
    failed = [r for r in rows if r.get("failure")]
    for r in failed:
        print(f"{r['speed_rpm']:.0f} rpm: not solved: {r['failure']}", file=sys.stderr)

    fig, (flow_axes, eta_axes) = plt.subplots(1, 2, figsize=(7.5, 3.4), constrained_layout=True)
    by_speed = {}
    for r in rows:
        if not r.get("failure"):
            by_speed.setdefault(r["speed_rpm"], []).append(r)
    for speed, points in sorted(by_speed.items()):
        points.sort(key=lambda r: r["delivery_pressure_bar"])
        p = [r["delivery_pressure_bar"] for r in points]
        line, = flow_axes.plot(p, [r["delivery_flow_lpm"] for r in points], "o-", ms=3)
        flow_axes.plot(p, [r["theoretical_flow_lpm"] for r in points], ":", color=line.get_color(), lw=1)
        eta_axes.plot(p, [r["volumetric_efficiency"] for r in points], "o-", ms=3, color=line.get_color(),
                      label=f"{speed:.0f} rpm")
    flow_axes.set_xlabel("delivery pressure (bar, gauge)")
    flow_axes.set_ylabel("delivery flow (L/min)")
    flow_axes.set_title("Pressure-flow curves (dotted: theoretical)", fontsize=9)
    flow_axes.set_ylim(bottom=0)
    # The efficiencies fan out to the lower right: the lower left of that panel is free.
    eta_axes.legend(fontsize=8, loc="lower left", frameon=False)
    eta_axes.set_xlabel("delivery pressure (bar, gauge)")
    eta_axes.set_ylabel("volumetric efficiency")
    eta_axes.set_title("Volumetric efficiency", fontsize=9)
    for axes in (flow_axes, eta_axes):
        axes.grid(alpha=0.3)
    fig.suptitle(f"{table.header['provenance']['case_name']}: steady state (cf. the paper's figure 9)", fontsize=10)
    # Each output complete or not at all: written beside its name, then renamed over it.
    def atomically(name, write):
        temporary = out / f".{name}.tmp"
        write(temporary)
        os.replace(temporary, out / name)

    atomically("figure9.svg", lambda p: fig.savefig(p, format="svg"))
    atomically("figure9.png", lambda p: fig.savefig(p, format="png", dpi=150))
    atomically("figure9.json", lambda p: p.write_text(json.dumps(rows, indent=2) + "\n"))
    print(f"wrote figure9.svg, figure9.png and figure9.json to {out}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
