#!/usr/bin/env bash
# Configures (Release) and builds gerosim in build/. Usage: scripts/build.sh [target ...]
# (no target: everything, including tests and benchmarks). Both Quick-start commands configure
# the same way, so switching between them never flips options or leaves stale test binaries.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DGEROSIM_BUILD_TESTS=ON -DGEROSIM_BUILD_BENCHMARKS=ON >/dev/null
if (($#)); then
  cmake --build "$root/build" --parallel "$(nproc)" --target "$@"
else
  cmake --build "$root/build" --parallel "$(nproc)"
fi
