#!/usr/bin/env bash
# The real corridor benchmark (../shared/data/real/corridor; Milford, IJRR 2013): for latent and
# template view cells, match every query frame against the reference traversal (recall@1 and the
# PR curve), and run reference-then-query as one sequence through lslam-run (loop closures).
# Usage: tools/experiments/corridor.sh [OUT_DIR]   (build first: tools/build.sh)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${LSLAM_BUILD_DIR:-$root/build}/apps
data=${LSLAM_CORRIDOR:-$root/../shared/data/real/corridor}
out=${1:-$root/corridor-output}
if [ ! -d "$data/ref" ]; then
  echo "corridor data not found at $data (it sits in ../shared beside the checkout); skipping" >&2
  exit 0
fi
rm -rf "$out" && mkdir -p "$out/sequence"
# One folder holding the reference then the query frames, for the single-sequence run.
i=0
for f in "$data"/ref/*.jpg "$data"/query/*.jpg; do ln -s "$f" "$out/sequence/$(printf '%06d' $i).jpg"; i=$((i + 1)); done
for kind in latent template; do
  key=$([ $kind = latent ] && echo latent_threshold || echo template_threshold)
  # Reference: every frame its own cell (threshold 0). Queries: threshold 1 keeps them matching the
  # reference cells; each query's best_cell is its nearest reference frame either way.
  "$bin/lslam-run" --log-level warn --view-cells "$kind" --images "$data/ref" --set "view_cells.$key=0" --out "$out/$kind-ref"
  "$bin/lslam-run" --log-level warn --view-cells "$kind" --images "$data/query" --set "view_cells.$key=1" \
    --load-map "$out/$kind-ref/map.json" --out "$out/$kind-query"
  "$bin/lslam-eval" place-recognition --reference-run "$out/$kind-ref" --query-run "$out/$kind-query" \
    --ground-truth "$data/ground_truth.csv" --out "$out/$kind-place-recognition.json"
  "$bin/lslam-run" --log-level warn --view-cells $kind --images "$out/sequence" --out "$out/$kind-sequence"
  echo "$kind one sequence: $(grep -o '"loop_closures": [0-9]*' "$out/$kind-sequence/summary.json")"
done
