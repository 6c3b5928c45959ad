#!/usr/bin/env bash
# Installs dependencies, builds everything (library, apps, tests, benchmarks) and runs the whole
# test suite under CTest, builds a downstream program against the installed package, then fuzzes
# every reader (scripts/fuzz.sh, about 10 minutes).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install-deps.sh"
# The tests that look at the output as a viewer would (VTK rendered with VTK, the HTML report in
# Chromium) need Debian's development-only tools; the main job never installs them.
"$root/scripts/install-dev-tools.sh"
"$root/scripts/build.sh"
cd "$root/build"
ctest --output-on-failure --parallel "$(nproc)" --timeout 900
# The installed CMake package: a downstream program (examples/cpp) configured and built against
# the install prefix alone, then run on the G78 case.
prefix="$root/build/install-check"
rm -rf "$prefix" "$root/build/example-cpp"
cmake --install "$root/build" --prefix "$prefix" > /dev/null
cmake -S "$root/examples/cpp" -B "$root/build/example-cpp" -DCMAKE_PREFIX_PATH="$prefix" > /dev/null
cmake --build "$root/build/example-cpp" --parallel "$(nproc)" > /dev/null
"$root/build/example-cpp/solve_one" "$root/meshes/g78/g78.toml"
# The docs and example pumps under the prefix, and an installed example that builds from there.
for f in share/doc/gerosim/licences.md share/doc/gerosim/your-own-pump.md share/doc/gerosim/README.md \
         share/gerosim/examples/g78/g78.toml share/gerosim/examples/step78/g78_pair.step share/gerosim/examples/python/figure9.py; do
  [[ -f "$prefix/$f" ]] || { echo "run-tests: cmake --install put no $f under $prefix" >&2; exit 1; }
done
"$prefix/bin/gerosim-geom" audit "$prefix/share/gerosim/examples/step78/step78.toml" --angle-steps 180 > /dev/null
# The installed Python package, imported from the prefix alone (outside the source tree).
module="$(find "$prefix" -name '_gerosim*.so' | head -1)"
[[ -n "$module" ]] || { echo "run-tests: cmake --install put no Python module under $prefix" >&2; exit 1; }
(cd / && PYTHONPATH="$(dirname "$(dirname "$module")")" /usr/bin/python3 -W ignore -c '
import sys, gerosim
table = gerosim.build_table(sys.argv[1], angle_steps=180)
point = gerosim.solve(table, sys.argv[2])
print("installed Python module", gerosim.__version__, "from", gerosim.__file__, ":", round(point["delivery_flow_lpm"], 4), "L/min")
' "$root/meshes/g78/g78.toml" "$root/meshes/g78/g78_operating.toml")
# Every reader fuzzed for a fixed time (clang + libFuzzer, ASan, UBSan); fails on any finding.
"$root/scripts/fuzz.sh"
