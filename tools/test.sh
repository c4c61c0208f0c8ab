#!/usr/bin/env bash
# Quick start, command 2: set up, build and run the whole test suite, then each libFuzzer target
# for 30 s (tools/fuzz.sh); what CI runs.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}

"$root/tools/build.sh"
(cd "$build" && ctest --output-on-failure --parallel "$(nproc)" --timeout 900)
LSLAM_BUILD_DIR="$build" "$root/tools/fuzz.sh" --seconds "${LSLAM_FUZZ_SECONDS:-30}"
