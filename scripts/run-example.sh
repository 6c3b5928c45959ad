#!/usr/bin/env bash
# The main job on the bundled G78 pump: installs dependencies, builds, computes the geometry
# table, audits it and writes tables, CSV, JSON and plots to out/g78/ (and the centring-error
# variant to out/g78-centring-errors/).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh" -DGEROSIM_BUILD_TESTS=OFF -DGEROSIM_BUILD_BENCHMARKS=OFF
geom="$root/build/apps/gerosim-geom"

run_case() {
  local case_file="$1" out="$2"
  mkdir -p "$out"
  "$geom" build "$case_file" -o "$out/table.gtb"
  "$geom" audit "$case_file" --table "$out/table.gtb" --json > "$out/audit.json.tmp" && mv "$out/audit.json.tmp" "$out/audit.json"
  "$geom" audit "$case_file" --table "$out/table.gtb" > "$out/audit.txt.tmp" && mv "$out/audit.txt.tmp" "$out/audit.txt"
  "$geom" export "$out/table.gtb" --csv -o "$out/table.csv"
  "$geom" plot "$case_file" --table "$out/table.gtb" -o "$out" --vtk-frames 48
  cat "$out/audit.txt"
}
run_case "$root/meshes/g78/g78.toml" "$root/out/g78"
run_case "$root/meshes/g78/g78_centring_errors.toml" "$root/out/g78-centring-errors"
echo "results in $root/out/g78 and $root/out/g78-centring-errors: table.gtb, table.csv, audit.json, audit.txt, features.svg, rotors.svg, vtk/ (open vtk/chambers.vtk.series in ParaView)"
