#!/usr/bin/env bash
# Installs dependencies, builds everything (library, apps, tests, benchmarks) and runs the whole
# test suite under CTest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
cd "$root/build"
ctest --output-on-failure --parallel "$(nproc)" --timeout 900
