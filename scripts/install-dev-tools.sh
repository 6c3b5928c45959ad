#!/usr/bin/env bash
# Installs the development-only tools (run as root; never needed to build or run gerosim, and
# never installed by the main job). The test script installs them for the tests that need them:
#   python3-ezdxf  DXF as CAD packages write it (meshes/dxf_blocks/make_dxf_blocks.py)
#   gmsh           STEP solids through OpenCASCADE (meshes/step_axes/make_step_axes.geo)
#   python3-vtk9   renders the VTK output (tests/python/test_vtk_render.py), under xvfb-run:
#   xvfb, xauth    Debian builds VTK for X only, so its off-screen window still needs a server
#   chromium       loads the HTML report headless (tests/python/test_html_report.py)
#   librsvg2-bin   rsvg-convert, to look at the SVG plots as pictures
#   python3-pandas the Python module's to_dataframe() (tests/python/test_gerosim.py)
# Run the writers with Debian's /usr/bin/python3, which these packages install into.
set -euo pipefail
packages=(python3-ezdxf gmsh python3-vtk9 xvfb xauth chromium librsvg2-bin python3-pandas)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
((${#missing[@]})) || exit 0
if [[ $(id -u) -ne 0 ]]; then
  echo "install-dev-tools: missing ${missing[*]}; run as root or: sudo apt-get install ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
