#!/usr/bin/env python3
"""Remakes the solver's convergence tables of docs/convergence.md from real runs (G78).

  PYTHONPATH=build/python python3 scripts/solver_convergence.py films   # lateral-film grid
  PYTHONPATH=build/python python3 scripts/solver_convergence.py line    # delivery-line segments

Prints Markdown tables on stdout (progress on stderr). The film table rebuilds G78 with other
[faces] grids; the line table solves the ripple set-up at 300 rpm with other [line] segments.
Slow by design (the finest line takes minutes): it is the reference, not a test.
"""

import pathlib
import re
import sys
import tempfile
import time
import warnings

import gerosim

ROOT = pathlib.Path(__file__).resolve().parents[1]
G78 = ROOT / "meshes" / "g78"


def case_with(tmp, faces):
    """G78's case with absolute CAD paths and a [faces] table of its own."""
    text = (G78 / "g78.toml").read_text()
    text = re.sub(r'file = "([^"]+)"', lambda m: f'file = "{G78 / m.group(1)}"', text)
    text += "\n[faces]\n" + "".join(f"{k} = {v}\n" for k, v in faces.items())
    path = pathlib.Path(tmp) / "case.toml"
    path.write_text(text)
    return path


def films():
    print("| cells across | film angles | build (s) | delivery flow (L/min) | drain flow (L/min) | outer face drag (N m) | axial force (N) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as tmp:
        for cells, angles in [(100, 32), (100, 64), (100, 128), (160, 64), (240, 128)]:
            print(f"films: {cells} cells, {angles} angles", file=sys.stderr)
            start = time.time()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                table = gerosim.build_table(case_with(tmp, {"cells_across": cells, "angle_steps": angles}))
            built = time.time() - start
            r = gerosim.solve(table, G78 / "g78_operating.toml")
            print(f"| {cells} | {angles} | {built:.1f} | {r['delivery_flow_lpm']:.5f} | {r['drain_flow_lpm']:.5f} | "
                  f"{r['friction_torque_parts_Nm']['face_drag_outer']:.5f} | {r['axial_force_mean_N']:.1f} |")


def line():
    print("| segments | sensor mean (bar) | sensor peak-to-peak (bar) | 1st harmonic, 35 Hz (bar) | 4th (bar) | 8th (bar) | solve (s) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        table = gerosim.build_table(G78 / "g78.toml")
    operating = (G78 / "g78_ripple.toml").read_text()
    with tempfile.TemporaryDirectory() as tmp:
        for segments in (20, 40, 80, 160):
            print(f"line: {segments} segments", file=sys.stderr)
            path = pathlib.Path(tmp) / "ripple.toml"
            path.write_text(re.sub(r"(?m)^segments = \d+.*$", f"segments = {segments}", operating))
            start = time.time()
            r = gerosim.solve(table, path, speed_rpm=300)
            took = time.time() - start
            pump_hz = 7 * 300 / 60
            harmonics = [s["amplitude"] for s in r["spectrum"]
                         if abs(s["frequency_hz"] / pump_hz - round(s["frequency_hz"] / pump_hz)) < 1e-6]
            print(f"| {segments} | {r['line']['sensor_pressure_mean_bar']:.4f} | {r['line']['sensor_ripple_pp_bar']:.3f} | "
                  f"{harmonics[0]:.4f} | {harmonics[3]:.4f} | {harmonics[7]:.4f} | {took:.1f} |")


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else ""
    if what not in ("films", "line"):
        sys.exit("usage: solver_convergence.py films|line")
    films() if what == "films" else line()
