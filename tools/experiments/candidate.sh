#!/usr/bin/env bash
# A candidate model on the tuning data only (docs/RESULTS.md, "Descriptor levers"): calibrates it
# on the tuning flights lab-tune-1 ... -5 and the real recordings' tuning parts (lslam-train
# calibrate; the real parts only bound the uncertainty limit), maps each flight with the calibrated
# copy and scores it (lslam-eval), then runs tools/experiments/real.sh with it and prints the
# tuning parts of the real table. The evaluation parts are left out of the print on purpose: a
# model is chosen on the tuning parts (they are in DIR/real/real.md for the record).
#   tools/experiments/candidate.sh --model MODEL.pt [--out DIR]
# Writes DIR/summary.md. Build first; the tuning flights are made in DIR/../flights when absent.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${LSLAM_BUILD_DIR:-$root/build}/apps
model="" out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --model) model=$(realpath "$2"); shift ;;
    --out) out=$2; shift ;;
    *) echo "usage: $0 --model MODEL.pt [--out DIR]" >&2; exit 2 ;;
  esac
  shift
done
[ -n "$model" ] || { echo "usage: $0 --model MODEL.pt [--out DIR]" >&2; exit 2; }
out=${out:-$root/candidate-output}
flights=$(dirname "$(realpath -m "$out")")/flights
mkdir -p "$out" "$flights"
for i in 1 2 3 4 5; do
  f=$flights/lab-tune-$i.h5
  [ -f "$f" ] || { "$bin/lslam-synth" --log-level warn --preset "lab-tune-$i" --out "$f.tmp" && mv "$f.tmp" "$f"; }
done
# The real recordings' tuning parts (real.sh's split: clip frames 0-75, TUM 0-17 s, corridor
# queries 0-54) count for the uncertainty limit too (no recording may lose more than 5 % of its
# frames to it); they have no ground truth here, so the threshold stays the lab's.
real=${LSLAM_REAL_DATA:-$root/../shared/data/real}
tuning=("$flights"/lab-tune-{1..5}.h5)
if [ -d "$real/drone-clip" ] && [ -d "$real/tum-fr1-rpy" ] && [ -d "$real/corridor" ]; then
  mkdir -p "$out/real-tuning"
  "$bin/lslam-import" --log-level error frames --video "$real/drone-clip/dataset_drone.mp4" --crop 160,174,291,218 \
    --last 75 --out "$out/real-tuning/clip.h5"
  "$bin/lslam-import" --log-level error frames --images "$real/tum-fr1-rpy/rgb" --last 169 --out "$out/real-tuning/tum.h5"
  "$bin/lslam-import" --log-level error frames --images "$real/corridor/query" --last 54 --out "$out/real-tuning/corridor.h5"
  tuning+=("$out"/real-tuning/{clip,tum,corridor}.h5)
else
  echo "real data not found at $real: calibrating on the lab flights only" >&2
fi
"$bin/lslam-train" calibrate --model "$model" --flights "${tuning[@]}" --out "$out/calibrated.pt" \
  2>&1 | grep "calibrated on" | sed 's/^\[[^]]*\] info //' > "$out/calibration.txt"
for i in 1 2 3 4 5; do
  "$bin/lslam-run" --log-level error --flight "$flights/lab-tune-$i.h5" --model "$out/calibrated.pt" --out "$out/run-$i"
  "$bin/lslam-eval" --log-level error --run "$out/run-$i" --flight "$flights/lab-tune-$i.h5" --out "$out/eval-$i"
done
"$root/tools/experiments/real.sh" --model "$out/calibrated.pt" --out "$out/real" > "$out/real.log" 2>&1
python3 - "$out" <<'EOF'
import json, sys
out = sys.argv[1]
lines = [open(f"{out}/calibration.txt").read().strip(), "",
         "| flight | view precision | recall | PR-AUC | closures true / false / unclear | map RMS / dead reckoning | frames without view |",
         "|---|---|---|---|---|---|---|"]
for i in range(1, 6):
    x = json.load(open(f"{out}/eval-{i}/report.json"))["runs"][0]
    c = x["accepted_closures"]
    ratio = x["map_rms_vs_dead_reckoning"]
    lines.append(f"| lab-tune-{i} | {x['precision']:.2f} | {x['recall']:.3f} | {x['pr_auc']:.3f} | "
                 f"{c['true']} / {c['false']} / {c['unclear']} | {'-' if ratio is None else f'{ratio:.3f}'} | "
                 f"{x['frames_without_view']} of {x['frames']} |")
lines.append("")
lines += [l for l in open(f"{out}/real/real.md").read().splitlines()
          if l.startswith("| recording") or l.startswith("|---") or ("| latent |" in l and "| evaluation |" not in l)]
open(f"{out}/summary.md", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
EOF
