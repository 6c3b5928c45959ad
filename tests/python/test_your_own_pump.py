"""docs/your-own-pump.md as a new user follows it: its STEP file copied into a fresh folder, each
`# file:` TOML block written and each ```sh block run in order (the ```console blocks are what
the user sees or types outside gerosim, not run), then the map, the ripple plot and the reports
the page promises are there and say what it says.
"""

import json
import os
import pathlib
import re
import shutil
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "your-own-pump.md"
APPS = [pathlib.Path(os.environ.get(k, ROOT / "build" / "apps" / n)).parent
        for k, n in (("GEROSIM_GEOM", "gerosim-geom"), ("GEROSIM_SOLVE", "gerosim-solve"), ("GEROSIM_STACKUP", "gerosim-stackup"))]


def test_the_page_takes_a_step_file_to_a_map_a_ripple_plot_and_reports(tmp_path):
    folder = tmp_path / "mypump"
    folder.mkdir()
    shutil.copy(ROOT / "meshes" / "step78" / "g78_pair.step", folder / "my_rotors.step")
    env = dict(os.environ, PATH=os.pathsep.join([str(p) for p in APPS] + [os.environ["PATH"]]))
    text = DOC.read_text(encoding="utf-8")
    steps = re.findall(r"```(sh|toml)\n(.*?)```", text, re.S)
    assert len(steps) >= 10, "the page lost its steps"
    outputs = []
    for kind, body in steps:
        if kind == "toml":
            name = re.match(r"# file: (\S+)\n", body)
            if name:
                (folder / name.group(1)).write_text(body, encoding="utf-8")
            continue
        r = subprocess.run(["bash", "-euo", "pipefail", "-c", body], cwd=folder, env=env, capture_output=True, text=True, encoding="utf-8", errors="replace")
        assert r.returncode == 0, f"{body}\n{r.stderr}"
        outputs.append(r.stderr + r.stdout)
    # The first audit names the two parts and lists the loops, as the page shows.
    assert "holds 2 separate parts" in outputs[0] and "loop 3: 629 points, area 78.539" in outputs[0]
    for line in re.findall(r"^  loop \d: .*?(?= \.\.\.)", text, re.M):
        assert line in outputs[0], line
    # The displacement the page quotes, and the bearing init sized from the outside loop.
    assert "3.73" in outputs[1] or "3.72" in outputs[1], outputs[1][:2000]
    operating = (folder / "my_pump_operating.toml").read_text(encoding="utf-8")
    assert "diameter_mm = 60" in operating
    for f in ("run/report.html", "run/ripple.svg", "run/summary.json", "run/vtk/chambers.vtk.series", "map/efficiency_map.svg",
              "map/report.html", "stackup/report.html", "stackup/histograms.svg"):
        assert (folder / f).is_file(), f
    summary = json.loads((folder / "run" / "summary.json").read_text(encoding="utf-8"))
    codes = [v["code"] for v in summary["validity"]]
    assert "assumed.film_split" in codes and "assumed.shaft_seals" in codes  # the notes the page names
    assert 0.8 < summary["volumetric_efficiency"] < 1
