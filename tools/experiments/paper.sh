#!/usr/bin/env bash
# The held-out experiment in one command (docs/RESULTS.md): generate the thirteen evaluation
# flights (lab-eval-1 ... -9, -drift ... -drift-4: routes, directions, heights, speeds,
# re-stocked labs and a large-drift odometry that no training or tuning flight has), map each with
# latent and with template view cells, evaluate both against ground truth beside the
# dead-reckoning baseline, and collect one table (heldout.md) with the per-flight reports, PR curves and maps.
#   tools/experiments/paper.sh [--model MODEL.pt | --train] [--out DIR] [--threads N] [--set key=value ...]
# Default model: the shipped data/models/lab/model.pt. --train first generates the seven
# training flights and trains configs/train/lab.json (hours on 2 cores). --set overrides the
# latent runs' config (a back end tune.sh chose for another model); the template runs keep theirs.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$root/paper-output
model=$root/data/models/lab/model.pt
train=0
threads=0
sets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --train) train=1 ;;
    --model) model=$(realpath "$2"); shift ;;
    --out) out=$2; shift ;;
    --threads) threads=$2; shift ;;
    --set) sets+=(--set "$2"); shift ;;
    *) echo "usage: $0 [--model MODEL.pt | --train] [--out DIR] [--threads N] [--set key=value ...]" >&2; exit 2 ;;
  esac
  shift
done
"$root/tools/build.sh"
bin=${LSLAM_BUILD_DIR:-$root/build}/apps
mkdir -p "$out/flights"
if [ "$train" = 1 ]; then
  for i in 1 2 3 4 5 6 7; do
    "$bin/lslam-synth" --log-level warn --preset lab-train-$i --out "$out/flights/lab-train-$i.h5"
  done
  rm -rf "$out/train"
  "$bin/lslam-train" --threads "$threads" --config "$root/configs/train/lab.json" --out "$out/train" \
    --data "$out"/flights/lab-train-{1,2,3,4,5,6,7}.h5
  model=$out/train/model.pt
fi
flights="lab-eval-1 lab-eval-2 lab-eval-3 lab-eval-drift lab-eval-4 lab-eval-5 lab-eval-drift-2 lab-eval-6 lab-eval-7
         lab-eval-drift-3 lab-eval-8 lab-eval-9 lab-eval-drift-4"
for f in $flights; do
  "$bin/lslam-synth" --log-level warn --preset "$f" --out "$out/flights/$f.h5" --preview "$out/$f/flight"
  # Each kind with the back end tune.sh chose for it: latent the defaults, templates their config.
  rm -rf "$out/$f/latent" "$out/$f/template"
  "$bin/lslam-run" --log-level warn --view-cells latent --model "$model" "${sets[@]}" --flight "$out/flights/$f.h5" \
    --out "$out/$f/latent"
  "$bin/lslam-run" --log-level warn --config "$root/configs/run/template.json" --flight "$out/flights/$f.h5" \
    --out "$out/$f/template"
  rm -rf "$out/$f/report"
  "$bin/lslam-eval" --log-level warn --run "$out/$f/latent" --run "$out/$f/template" --flight "$out/flights/$f.h5" \
    --out "$out/$f/report"
done
# shellcheck disable=SC2086  # $flights is a list of names, split on purpose
python3 - "$out" $flights > "$out/heldout.md" <<'PY'
import json, sys
out, flights = sys.argv[1], sys.argv[2:]
print("| flight | map | RMS / max (m) | RMS / dead reckoning | shape RMS (m) | nodes RMS (m) / vs map | "
      "offsets p95 (m) | accepted closures true / false / unclear | precision / recall | PR-AUC | P>=0.98 recall |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for f in flights:
    runs = json.load(open(f"{out}/{f}/report/report.json"))["runs"]
    dr = runs[0]["dead_reckoning_error_m"]
    # Frames with an earlier view of the same place and heading: where a loop can close at all.
    revisits = 100 * runs[0]["revisits"] / runs[0]["frames"]
    print(f"| {f} | dead reckoning (revisits {revisits:.0f} %) | {dr['rms']:.2f} / {dr['max']:.2f} | 1 | "
          f"{runs[0]['shape_error_m']['dead_reckoning']:.2f} | | | | | | |")
    for r in runs:
        c = r["accepted_closures"]
        flag = " **(false loop closure)**" if c["false"] else ""
        # The highest recall at which the precision-recall curve still has precision >= 0.98.
        safe = max([rec for _, prec, rec in r["pr_curve"] if prec >= 0.98], default=0.0)
        print(f"| {f} | {r['view_cells']}{flag} | {r['map_error_m']['rms']:.2f} / {r['map_error_m']['max']:.2f} | "
              f"{r['map_rms_vs_dead_reckoning']:.2f} | {r['shape_error_m']['map']:.2f} | "
              f"{r['node_error_m']['rms']:.2f} / {r['node_error_m']['vs_map']:.2f} | {r['offset_m']['p95']:.2f} | "
              f"{c['true']} / {c['false']} / {c['unclear']} | "
              f"{r['precision']:.3f} / {r['recall']:.3f} | {r['pr_auc']:.3f} | {safe:.3f} |")
PY
cat "$out/heldout.md"
echo
echo "Per flight: $out/<flight>/report/report.md, pr_curves.png, maps; $out/<flight>/<kind>/map.png"
