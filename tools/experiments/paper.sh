#!/usr/bin/env bash
# The paper's experiment in one command: generate the seven lab training flights and the lab test
# flight, train (lab-quick; --full: the paper's 500 epochs), map the test flight with latent and
# with template view cells, evaluate both, and collect the report, the PR curves and the
# Figure 2-style maps in one folder.
#   tools/experiments/paper.sh [--full | --model MODEL.pt] [--out DIR] [--threads N]
# --model skips training and uses that model (e.g. the shipped data/models/lab-quick/model.pt).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$root/paper-output
train_config=$root/configs/train/lab-quick.json
model=""
threads=0
while [ $# -gt 0 ]; do
  case "$1" in
    --full) train_config=$root/configs/train/lab.json ;;
    --model) model=$(realpath "$2"); shift ;;
    --out) out=$2; shift ;;
    --threads) threads=$2; shift ;;
    *) echo "usage: $0 [--full | --model MODEL.pt] [--out DIR] [--threads N]" >&2; exit 2 ;;
  esac
  shift
done
"$root/tools/build.sh"
bin=${LSLAM_BUILD_DIR:-$root/build}/apps
mkdir -p "$out/flights"
for i in 1 2 3 4 5 6 7; do
  [ -n "$model" ] || "$bin/lslam-synth" --log-level warn --preset lab-train-$i --out "$out/flights/lab-train-$i.h5"
done
"$bin/lslam-synth" --log-level warn --preset lab-test --out "$out/flights/lab-test.h5" --preview "$out/flight"
if [ -z "$model" ]; then
  rm -rf "$out/train"
  "$bin/lslam-train" --threads "$threads" --config "$train_config" --out "$out/train" \
    --data "$out"/flights/lab-train-{1,2,3,4,5,6,7}.h5
  model=$out/train/model.pt
fi
for kind in latent template; do
  rm -rf "$out/$kind"
  "$bin/lslam-run" --log-level warn --view-cells $kind --model "$model" --flight "$out/flights/lab-test.h5" --out "$out/$kind"
  cp "$out/$kind/map.png" "$out/figure2-$kind.png"
done
rm -rf "$out/report"
"$bin/lslam-eval" --run "$out/latent" --run "$out/template" --flight "$out/flights/lab-test.h5" --out "$out/report"
echo
echo "Report: $out/report/report.md (PR curves: $out/report/pr_curves.png)"
echo "Figure 2: $out/figure2-latent.png and $out/figure2-template.png"
