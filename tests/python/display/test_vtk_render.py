"""The VTK output rendered as ParaView would: VTK's own reader and OpenGL renderer (Debian's
python3-vtk9, off-screen under xvfb-run: tests/CMakeLists.txt), every region's covered pixels
against the area its outline encloses (shoelace, an independent computation), and a solve's
fields on the chambers against the solver's own volumes.

A concave region drawn as one VTK POLYGON cell is what the files used to hold; the test draws one
that way too and shows that the pixel check catches it.
"""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import vtk  # noqa: E402  (python3-vtk9: a missing module fails the test, it is not skipped)
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[3]
G78 = ROOT / "meshes" / "g78" / "g78.toml"
OPERATING = ROOT / "meshes" / "g78" / "g78_operating.toml"
GEOM = os.environ.get("GEROSIM_GEOM", str(ROOT / "build" / "apps" / "gerosim-geom"))
SOLVE = os.environ.get("GEROSIM_SOLVE", str(ROOT / "build" / "apps" / "gerosim-solve"))
PIXELS = 1200


def run(*args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True, encoding="utf-8", errors="replace")
    assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    d = tmp_path_factory.mktemp("vtk")
    run(GEOM, "build", G78, "-o", d / "g78.gtb", "--angle-steps", 180, "--quiet")
    run(SOLVE, "run", d / "g78.gtb", "-c", OPERATING, "-o", d / "solve")
    run(GEOM, "vtk", G78, "--solution", d / "solve", "-o", d / "vtk", "--frames", 5)
    run(GEOM, "vtk", G78, "-o", d / "geometry", "--frames", 3)
    return d


def read(path):
    r = vtk.vtkPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    return r.GetOutput()


def loops_of(poly, ids, wanted):
    """The closed polylines of the cells whose id is `wanted`, as (n, 2) arrays."""
    pts = vtk_to_numpy(poly.GetPoints().GetData())[:, :2]
    lines = poly.GetLines()
    lines.InitTraversal()
    out, ids_list, cell = [], vtk.vtkIdList(), 0
    while lines.GetNextCell(ids_list):
        if ids[cell] == wanted:
            out.append(pts[[ids_list.GetId(i) for i in range(ids_list.GetNumberOfIds() - 1)]])
        cell += 1
    return out


def shoelace(loop):
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def enclosed_area_and_perimeter(loops):
    """First loop the outline, the rest holes (the files' order)."""
    area = abs(shoelace(loops[0])) - sum(abs(shoelace(h)) for h in loops[1:])
    perimeter = sum(np.sum(np.hypot(*(np.roll(l, -1, axis=0) - l).T)) for l in loops)
    return area, perimeter


class Window:
    """One off-screen window for every picture (one X connection: a window per picture aborted
    under load)."""

    def __init__(self):
        self.window = vtk.vtkRenderWindow()
        self.window.SetOffScreenRendering(1)
        self.window.SetMultiSamples(0)
        self.window.SetSize(PIXELS, PIXELS)
        self.renderer = vtk.vtkRenderer()
        self.renderer.SetBackground(0, 0, 0)
        self.window.AddRenderer(self.renderer)

    def covered_pixels(self, poly, bounds):
        """Pixels the polygons of `poly` cover, drawn white on black in a square orthographic
        view of `bounds` (x0, x1, y0, y1, mm); returns (pixel count, mm per pixel)."""
        x0, x1, y0, y1 = bounds
        half = 0.55 * max(x1 - x0, y1 - y0)
        mapper = vtk.vtkPolyDataMapper()
        mapper.SetInputData(poly)
        mapper.ScalarVisibilityOff()
        actor = vtk.vtkActor()
        actor.SetMapper(mapper)
        actor.GetProperty().SetColor(1, 1, 1)
        actor.GetProperty().LightingOff()
        self.renderer.RemoveAllViewProps()
        self.renderer.AddActor(actor)
        camera = self.renderer.GetActiveCamera()
        camera.ParallelProjectionOn()
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        camera.SetFocalPoint(cx, cy, 0)
        camera.SetPosition(cx, cy, 100)
        camera.SetViewUp(0, 1, 0)
        camera.SetParallelScale(half)
        self.renderer.ResetCameraClippingRange()
        self.window.Render()
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(self.window)
        grab.ReadFrontBufferOff()
        grab.Update()
        image = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars())
        return int(np.count_nonzero(image[:, 0] > 127)), 2 * half / PIXELS


@pytest.fixture(scope="module")
def window():
    w = Window()
    yield w
    w.window.Finalize()


def triangles_of(poly, ids, wanted):
    """A polydata of the triangles (no lines) of the cells whose id is `wanted`."""
    out = vtk.vtkPolyData()
    out.SetPoints(poly.GetPoints())
    cells = vtk.vtkCellArray()
    n_lines = poly.GetNumberOfLines()
    polys = poly.GetPolys()
    polys.InitTraversal()
    ids_list, cell = vtk.vtkIdList(), 0
    while polys.GetNextCell(ids_list):
        if ids[n_lines + cell] == wanted:
            cells.InsertNextCell(ids_list)
        cell += 1
    out.SetPolys(cells)
    return out


def one_polygon(loop):
    """The loop as a single POLYGON cell: how the files drew regions before."""
    out = vtk.vtkPolyData()
    points = vtk.vtkPoints()
    cell = vtk.vtkPolygon()
    cell.GetPointIds().SetNumberOfIds(len(loop))
    for i, (x, y) in enumerate(loop):
        points.InsertNextPoint(x, y, 0)
        cell.GetPointIds().SetId(i, i)
    cells = vtk.vtkCellArray()
    cells.InsertNextCell(cell)
    out.SetPoints(points)
    out.SetPolys(cells)
    return out


def check_regions(window, path, id_name):
    """Every region's pixels against its outline's area: the error allowed is half a pixel along
    the boundary plus 0.5 %. Returns the worst relative error of one-POLYGON drawings."""
    poly = read(path)
    ids = vtk_to_numpy(poly.GetCellData().GetArray(id_name))
    worst_polygon_error = 0.0
    checked = 0
    for wanted in np.unique(ids):
        loops = loops_of(poly, ids, wanted)
        area, perimeter = enclosed_area_and_perimeter(loops)
        allpts = np.vstack(loops)
        bounds = (allpts[:, 0].min(), allpts[:, 0].max(), allpts[:, 1].min(), allpts[:, 1].max())
        count, mm = window.covered_pixels(triangles_of(poly, ids, wanted), bounds)
        tolerance = 0.5 * perimeter * mm + 0.005 * area
        assert abs(count * mm * mm - area) <= tolerance, (path.name, id_name, wanted, count * mm * mm, area)
        if len(loops) == 1 and area > 1.0:
            count, mm = window.covered_pixels(one_polygon(loops[0]), bounds)
            worst_polygon_error = max(worst_polygon_error, abs(count * mm * mm - area) / area)
        checked += 1
    assert checked > 0
    return worst_polygon_error


def test_chambers_rotors_and_ports_cover_their_areas(solved, window):
    worst = 0.0
    for f in ("chambers_0000.vtk", "chambers_0002.vtk"):
        worst = max(worst, check_regions(window, solved / "vtk" / f, "dc"))
    check_regions(window, solved / "vtk" / "rotors_0001.vtk", "rotor")
    check_regions(window, solved / "vtk" / "ports.vtk", "part")
    check_regions(window, solved / "geometry" / "chambers_0001.vtk", "dc")
    # The check is sharp enough to see the old drawing: a concave chamber as one POLYGON cell.
    print(f"one-POLYGON chambers: worst area error {worst:.1%}")
    assert worst > 0.02, f"one-POLYGON chambers came out within {worst:.3%} of their area: the check would not see them"


def test_solution_fields_and_times(solved):
    series = json.loads((solved / "vtk" / "chambers.vtk.series").read_text(encoding="utf-8"))
    times = [f["time"] for f in series["files"]]
    summary = json.loads((solved / "solve" / "summary.json").read_text(encoding="utf-8"))
    speed = summary["speed_rpm"]
    cycle_s = 60.0 / speed * 8 / 7  # one outer-rotor revolution of G78 (z_i 7, z_o 8)
    assert times[0] == 0 and all(b > a for a, b in zip(times, times[1:])) and times[-1] < cycle_s
    poly = read(solved / "vtk" / f"{pathlib.Path(series['files'][2]['name'])}")
    data = poly.GetCellData()
    for name in ("p_bar", "V_mm3", "gas_fraction", "q_from_suction_lpm", "q_from_delivery_lpm", "volume_mm3"):
        assert data.GetArray(name) is not None, name
    # The solver's chamber k is the geometry's chamber k at that angle.
    v_solver, v_geometry = vtk_to_numpy(data.GetArray("V_mm3")), vtk_to_numpy(data.GetArray("volume_mm3"))
    assert np.allclose(v_solver, v_geometry, rtol=0.01, atol=0.5)
    p = vtk_to_numpy(data.GetArray("p_bar"))
    assert p.min() < 1 and p.max() > 9  # suction side near 0 bar gauge, delivery side near 10
