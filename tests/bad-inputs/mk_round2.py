#!/usr/bin/env python3
"""Writes the bad inputs of the second hostile campaign (issue: safe by default, round two) that
are made rather than kept: each is small or generated from a rule. Run once in
tests/bad-inputs (the files are committed); the rows using them are R2_* in expected.toml."""
import pathlib

here = pathlib.Path(__file__).resolve().parent


def case(name, inner, extra=""):
    """A G78-like case with this inner rotor file (the D_* cases' shape)."""
    (here / name).write_text(
        'name = "t"\n[rotors]\ninner_teeth = 7\nwidth_mm = 10.0\n[rotors.inner]\nfile = "%s"\n'
        '[rotors.outer]\nfile = "g78_outer.txt"\n[ports.suction]\nfile = "g78_suction.txt"\n'
        '[ports.delivery]\nfile = "g78_delivery.txt"\n[placement]\neccentricity_mm = 2.0\n%s'
        "[grid]\nangle_steps = 64\n" % (inner, extra))


def dxf(name, entity):
    (here / name).write_text("0\nSECTION\n2\nENTITIES\n" + entity + "0\nENDSEC\n0\nEOF\n")


# An ARC whose start angle is 1e20 deg: `a1 += 2 pi` never reached the end angle.
dxf("dxf_arc_1e20.dxf", "0\nARC\n8\n0\n10\n0\n20\n0\n40\n10\n50\n1e20\n51\n90\n")
case("R2_dxf_arc_1e20.toml", "dxf_arc_1e20.dxf")
# A closed LWPOLYLINE whose bulge of 1e308 made NaN points (llround(NaN) is undefined).
dxf("dxf_bulge_1e308.dxf", "0\nLWPOLYLINE\n8\n0\n90\n2\n70\n1\n10\n0\n20\n0\n42\n1e308\n10\n10\n20\n0\n")
case("R2_dxf_bulge_1e308.toml", "dxf_bulge_1e308.dxf")
# A TXT outline written with decimal commas: "12,5 3" read as x = 12, y = 5, z = 3.
lines = (here / "../../meshes/g78/g78_inner.txt").read_text().splitlines()
points = [l for l in lines if l.strip() and not l.startswith("#")]
(here / "decimal_comma.txt").write_text("".join(p.replace(".", ",") + "\n" for p in points))
case("R2_txt_decimal_comma.toml", "decimal_comma.txt")
# The G78 inner outline saved as UTF-16 (Windows Notepad's "Unicode").
(here / "utf16_inner.txt").write_bytes("\n".join(points).encode("utf-16"))
case("R2_txt_utf16.toml", "utf16_inner.txt")
# The G78 case with a UTF-8 byte-order mark and classic-Mac line ends: read as it is.
g78 = (here / "../../meshes/g78/g78.toml").read_text()
(here / "R2_case_bom_cr.toml").write_bytes(b"\xef\xbb\xbf" + g78.replace("\n", "\r").encode())
# A key of 200 000 dotted parts (toml++ recursed per part and overflowed the stack).
(here / "R2_toml_dotted_200000.toml").write_text('name = "t"\n' + ".".join(["a"] * 200000) + " = 1\n")
# A film of 0 um: zero face drag, a higher efficiency "result".
operating = (here / "../../meshes/g78/g78_operating.toml").read_text()
(here / "R2_film_zero.toml").write_text(operating.replace("film_port_side_um = 20.0", "film_port_side_um = 0.0"))
# A STEP pair with units = "in": OpenCASCADE already reads the file in mm, so the old code made the
# rotors 25.4 times too large.
step = (here / "../../meshes/step78/step78.toml").read_text()
# (test_bad_inputs.cpp copies meshes/step78 and meshes/g78 beside these files.)
step = step.replace('file = "g78_pair.step"', 'file = "g78_pair.step"\nunits = "in"', 1).replace('"../g78/', '"')
(here / "R2_step_units_in.toml").write_text(step)
# An inner tooth count of 7.9 (was truncated to 7) and of 2^40 + 7.
(here / "R2_teeth_7_9.toml").write_text(g78.replace("inner_teeth = 7", "inner_teeth = 7.9"))
(here / "R2_teeth_2p40.toml").write_text(g78.replace("inner_teeth = 7", "inner_teeth = %d" % (2**40 + 7)))
# A 300 x 300 grid of outer-rotor positions: 90 000 tables.
grid = ", ".join("%.4f" % (-0.03 + 0.06 * i / 299) for i in range(300))
(here / "R2_positions_300.toml").write_text(g78 + "\n[positions]\nouter_dx_mm = [%s]\nouter_dy_mm = [%s]\n" % (grid, grid))
# G78's operating file for the base table, which has no face-film columns: one laminar slot.
(here / "R2_slot_operating.toml").write_text(operating.replace('lateral = "reynolds"', 'lateral = "slot"', 1))
# Arrays and inline tables nested 100 000 deep (toml++ stops at its TOML_MAX_NESTED_VALUES, 256).
(here / "R2_toml_nested_arrays.toml").write_text('name = "t"\nx = ' + "[" * 100000 + "]" * 100000 + "\n")
(here / "R2_toml_nested_inline.toml").write_text('name = "t"\nx = ' + "{a = " * 100000 + "1" + "}" * 100000 + "\n")
# The G78 inner rotor as a DXF saved in UTF-16 and with a UTF-8 byte-order mark.
dxf_text = (here / "../../meshes/g78/g78_inner.dxf").read_text()
(here / "utf16_inner.dxf").write_bytes(dxf_text.encode("utf-16"))
case("R2_dxf_utf16.toml", "utf16_inner.dxf")
(here / "bom_inner.dxf").write_bytes(b"\xef\xbb\xbf" + dxf_text.encode())
case("R2_dxf_bom.toml", "bom_inner.dxf")
# The start of the G78 inner rotor (a binary STL) rewritten as ASCII STL and saved as UTF-16 (the
# encoding is refused before any facet is read; test_safety.cpp reads the whole rotor with a BOM).
import struct
binary = (here / "../../meshes/g78/g78_inner.stl").read_bytes()
(count,) = struct.unpack_from("<I", binary, 80)
facets = []
for t in range(min(count, 20)):
    v = struct.unpack_from("<12f", binary, 84 + 50 * t)
    facets.append("facet normal %g %g %g\n outer loop\n" % v[:3] +
                  "".join("  vertex %.9g %.9g %.9g\n" % v[3 + 3 * k:6 + 3 * k] for k in range(3)) + " endloop\nendfacet\n")
ascii_stl = "solid g78_inner\n" + "".join(facets) + "endsolid g78_inner\n"
(here / "utf16_inner.stl").write_bytes(ascii_stl[:4000].encode("utf-16"))
case("R2_stl_utf16.toml", "utf16_inner.stl")
# Non-finite and absurd points: an axis at infinity ("reaches 0 mm from its axis"), a pick point
# of NaN ("no loop contains (nan, 0)").
(here / "R2_axis_inf.toml").write_text(g78.replace("axis = [0.0, 0.0]", "axis = [inf, 0.0]", 1))
(here / "R2_axis_1e300.toml").write_text(g78.replace("axis = [0.0, 0.0]", "axis = [1e300, 0.0]", 1))
(here / "R2_pick_nan.toml").write_text(g78.replace("axis = [0.0, 0.0]", "axis = [0.0, 0.0]\npick_point = [nan, 0.0]", 1))

# Round two's classes as crash reproducers and fuzz seeds (tests/fuzz/regressions: replayed by
# Reliability.EveryCrashReproducerGivesAGerosimError and seeding scripts/fuzz.sh).
import shutil
import sys
sys.path.insert(0, str(here))
from gtb import build as build_gtb

regressions = here / "../fuzz/regressions"
shutil.copy(here / "dxf_arc_1e20.dxf", regressions / "dxf-r2-arc-angle-1e20-endless-loop")
shutil.copy(here / "dxf_bulge_1e308.dxf", regressions / "dxf-r2-bulge-1e308-nan-points")
(regressions / "dxf-r2-utf16").write_bytes(dxf_text[:400].encode("utf-16"))
(regressions / "stl-r2-utf16").write_bytes(ascii_stl[:400].encode("utf-16"))
(regressions / "case-r2-key-of-1000-dotted-parts").write_text('name = "t"\n' + ".".join(["a"] * 1000) + " = 1\n")
(regressions / "case-r2-inner-teeth-7.9").write_text(g78.replace("inner_teeth = 7", "inner_teeth = 7.9"))
# A table header nested 1000 deep (100 000 overflowed the stack of every reader of tables).
(regressions / "table-r2-header-nested-1000").write_bytes(build_gtb(None, b"", hdr_text=b"[" * 1000 + b"]" * 1000))
# A pin ring drawn at 1e-5 mm: 12.6 million points per outline (test_bad_inputs.cpp copies
# meshes/pinring89 beside these files).
pins = (here / "../../meshes/pinring89/pinring89_fit.toml").read_text()
(here / "R2_pins_resolution_1e-5.toml").write_text(pins.replace("bore_radius_mm = 20.5 }", "bore_radius_mm = 20.5, resolution_mm = 1e-5 }", 1))
