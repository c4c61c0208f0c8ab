#!/usr/bin/env bash
# Quick start, command 1: set up, build, and show each app. (The mapping demo replaces this once
# lslam-synth, lslam-train and lslam-run exist: issues #3-#6.)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}

"$root/tools/build.sh"
for app in lslam-synth lslam-train lslam-run lslam-eval; do
  echo
  echo "==================== $app --help"
  "$build/apps/$app" --help
done
