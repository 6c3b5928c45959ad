#!/usr/bin/env bash
# Convergence of the G78 geometric features with profile resolution and angle step
# (docs/convergence.md). Uses the parametric G78 so that the resolution can be varied.
# Usage: scripts/convergence-study.sh [out-folder]   (needs a build in build/)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
geom="$root/build/apps/gerosim-geom"
out="${1:-$root/out/convergence}"
mkdir -p "$out"
case_for() {  # resolution_mm angle_steps
  cat > "$out/g78_r$1_n$2.toml" <<TOML
name = "G78 resolution $1 mm, $2 steps"
[generator]
inner_teeth = 7
eccentricity_mm = 2.0
arc_radius_mm = 6.0
arc_centre_radius_mm = 21.0
root_radius_mm = 20.0
width_mm = 10.0
tip_clearance_mm = 0.03
resolution_mm = $1
port_resolution_mm = $(awk "BEGIN{print 2*$1}")
[grid]
angle_steps = $2
TOML
  echo "$out/g78_r$1_n$2.toml"
}
summary() {  # case -> one CSV line of audit figures
  "$geom" audit "$1" --json 2>/dev/null | python3 -c '
import json,sys
a=json.load(sys.stdin)
print(",".join(str(x) for x in [a["displacement_cm3_per_rev"], a["chambers"][0]["volume_max_mm3"], a["chambers"][0]["volume_min_mm3"],
  a["port_area_max_mm2"]["suction"], a["min_tip_gap_um"], a["max_tip_gap_um"], a["kinematic_flow_irregularity"], a["volume_continuity_residual"]]))'
}
header="resolution_mm,angle_steps,displacement_cm3_per_rev,volume_max_mm3,volume_min_mm3,port_area_max_mm2,min_tip_gap_um,max_tip_gap_um,kinematic_irregularity,volume_continuity_residual,seconds"
echo "$header" > "$out/convergence.csv.tmp"
for r in 0.4 0.2 0.1 0.05; do
  start=$(date +%s.%N); line=$(summary "$(case_for $r 1440)"); end=$(date +%s.%N)
  echo "$r,1440,$line,$(awk "BEGIN{print $end-$start}")" | tee -a "$out/convergence.csv.tmp"
done
for n in 180 360 720 2880; do
  start=$(date +%s.%N); line=$(summary "$(case_for 0.1 $n)"); end=$(date +%s.%N)
  echo "0.1,$n,$line,$(awk "BEGIN{print $end-$start}")" | tee -a "$out/convergence.csv.tmp"
done
mv "$out/convergence.csv.tmp" "$out/convergence.csv"
echo "wrote $out/convergence.csv" >&2
