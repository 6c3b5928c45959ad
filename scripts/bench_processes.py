#!/usr/bin/env python3
"""Whole-process timings of the commands a user runs on G78 (docs/performance.md), for two
builds side by side: each command runs alternately in the old and the new build, so that both
see the same machine load, and the medians and their ratio are printed.

    scripts/bench_processes.py --old /tmp/old/build --new build [--repeat 7]

Without --old, only the new build is timed. Outputs go to a temporary folder."""
import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MESHES = ROOT / "meshes" / "g78"


def commands(build: Path, work: Path):
    geom, solve = build / "apps" / "gerosim-geom", build / "apps" / "gerosim-solve"
    table = work / f"table-{build.name}-{abs(hash(str(build)))}.gtb"
    operating = MESHES / "g78_operating.toml"
    return table, [
        ("G78 table, 1440 angles (gerosim-geom build)", [geom, "build", MESHES / "g78.toml", "-o", table]),
        ("one point, 1000 rpm 10 bar (gerosim-solve run --json)", [solve, "run", table, "-c", operating, "--json"]),
        ("24-point sweep on 2 threads (gerosim-solve sweep)",
         [solve, "sweep", table, "-c", operating, "-j", "2", "--json"]),
        ("one point against a load orifice of 1.8 mm2", [solve, "run", table, "-c", operating, "--load-orifice-mm2", "1.8",
                                                         "--json"]),
        ("the same with the delivery line", [solve, "run", table, "-c", MESHES / "g78_ripple.toml", "--speed-rpm", "300",
                                             "--json"]),
    ]


def timed(argv):
    started = time.perf_counter()
    done = subprocess.run([str(a) for a in argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    elapsed = time.perf_counter() - started
    if done.returncode != 0:
        sys.exit(f"{' '.join(map(str, argv))} failed ({done.returncode}): {done.stderr.strip()[-400:]}")
    return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--new", type=Path, default=ROOT / "build")
    parser.add_argument("--old", type=Path)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    builds = [b.resolve() for b in ([args.old] if args.old else []) + [args.new]]
    with tempfile.TemporaryDirectory() as work:
        plans = [commands(b, Path(work)) for b in builds]
        for table, steps in plans:  # the tables first: the solver commands read them
            timed(steps[0][1])
        for i, (name, _) in enumerate(plans[0][1]):
            times = [[] for _ in builds]
            for r in range(args.repeat):
                for b, (_, steps) in enumerate(plans):
                    times[b].append(timed(steps[i][1]))
                print(f"\r{name}: {r + 1}/{args.repeat}", end="", file=sys.stderr, flush=True)
            print("\r", end="", file=sys.stderr)
            medians = [statistics.median(t) for t in times]
            line = f"{name}: " + ", ".join(f"{b.parent.name}/{b.name} {m:.3f} s" for b, m in zip(builds, medians))
            if len(builds) == 2:
                line += f", ratio old/new {medians[0] / medians[1]:.2f}"
            print(line, flush=True)


if __name__ == "__main__":
    main()
