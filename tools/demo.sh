#!/usr/bin/env bash
# Quick start, command 1: set up, build, generate a synthetic lab flight with its previews, and
# show each app. (The mapping demo replaces this once lslam-train and lslam-run exist: #4-#6.)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}

"$root/tools/build.sh"
for app in lslam-synth lslam-train lslam-run lslam-eval; do
  echo
  echo "==================== $app --help"
  "$build/apps/$app" --help
done

out=${LSLAM_DEMO_DIR:-$root/demo-output}
mkdir -p "$out"
echo
echo "==================== lslam-synth --preset lab-test"
"$build/apps/lslam-synth" --preset lab-test --out "$out/lab-test.h5" --preview "$out/preview"
echo
echo "Flight: $out/lab-test.h5"
echo "Look at: $out/preview/contact_sheet.png (sampled frames) and $out/preview/route.png (route,"
echo "ground truth in green, odometry with its resets in red)"
