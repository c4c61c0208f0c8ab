#!/usr/bin/env bash
# Quick start, command 1: set up and build, generate a fresh synthetic lab-test flight (look-alike
# aisles, resetting odometry, ground truth), map it with the shipped model (latent view cells)
# and with RatSLAM's pixel templates, evaluate both, and say where the figures and numbers are.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}
out=${LSLAM_DEMO_DIR:-$root/demo-output}

"$root/tools/build.sh"
mkdir -p "$out"
echo
echo "== lslam-synth --preset lab-test"
"$build/apps/lslam-synth" --preset lab-test --out "$out/lab-test.h5" --preview "$out/flight"
# Each kind with its tuned back end: latent the defaults (configs/run/default.json), templates
# configs/run/template.json.
for kind in latent template; do
  config=$root/configs/run/$([ "$kind" = latent ] && echo default || echo template).json
  echo
  echo "== lslam-run --config configs/run/$(basename "$config") (model: data/models/lab/model.pt)"
  rm -rf "$out/map-$kind"
  "$build/apps/lslam-run" --config "$config" --flight "$out/lab-test.h5" --out "$out/map-$kind"
done
echo
echo "== lslam-eval (latent vs template against the ground truth)"
rm -rf "$out/report"
"$build/apps/lslam-eval" --run "$out/map-latent" --run "$out/map-template" --flight "$out/lab-test.h5" --out "$out/report"
echo
echo "Done. Look at:"
echo "  $out/report/report.md       precision / recall / PR-AUC / map error, latent vs template"
echo "  $out/report/pr_curves.png   the precision-recall curves"
echo "  $out/map-latent/map.png     ground truth | raw odometry | experience map (latent view cells)"
echo "  $out/map-template/map.png   the same with pixel templates"
echo "  $out/map-*/summary.json     loop closures, map error vs ground truth, per-stage latency"
echo "  $out/flight/contact_sheet.png, $out/flight/route.png   the flight itself"
