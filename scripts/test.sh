#!/usr/bin/env bash
# The test command: installs dependencies, configures, builds (Ninja) and runs every test.
#   scripts/test.sh [ctest args...]     e.g. scripts/test.sh -R scenario
# BUILD_DIR (default build) and BUILD_TYPE (default Release) may be set in the environment.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}

"$root/scripts/install_deps.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" \
  -DTELEOP_BUILD_TESTS=ON -DTELEOP_BUILD_BENCHMARKS=ON
cmake --build "$build" --parallel "$(nproc)"
ctest --test-dir "$build" --output-on-failure --timeout 600 "$@"
