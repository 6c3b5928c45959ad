#!/usr/bin/env bash
# Installs dependencies, builds everything (library, apps, tests, benchmarks) and runs the whole
# test suite under CTest, then fuzzes every reader (scripts/fuzz.sh, about 10 minutes).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
cd "$root/build"
ctest --output-on-failure --parallel "$(nproc)" --timeout 900
# Every reader fuzzed for a fixed time (clang + libFuzzer, ASan, UBSan); fails on any finding.
"$root/scripts/fuzz.sh"
