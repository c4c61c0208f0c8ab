#!/usr/bin/env bash
# Quick start, command 2: set up, build and run the whole test suite (what CI runs).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}

"$root/tools/build.sh"
cd "$build"
ctest --output-on-failure --parallel "$(nproc)" --timeout 900
