#!/usr/bin/env bash
# Chooses the back end's thresholds on the tuning flights only (docs/RESULTS.md, "Flights"):
# the lab-test route (seeds 100 and 200). For each kind of view cells it sweeps the match
# threshold and the experience map's odometry gate (closure_gate_m, closure_gate_per_m), maps
# both tuning flights, evaluates them, and picks the setting with no false loop closure on either
# flight and, among those, the lowest mean map RMS relative to dead reckoning.
#   tools/experiments/tune.sh [--model MODEL.pt] [--out DIR]
# Prints the table (DIR/tuning.tsv) and the chosen settings (DIR/chosen.txt). Build first.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${LSLAM_BUILD_DIR:-$root/build}/apps
out=$root/tuning-output
model=$root/data/models/lab/model.pt
while [ $# -gt 0 ]; do
  case "$1" in
    --model) model=$(realpath "$2"); shift ;;
    --out) out=$2; shift ;;
    *) echo "usage: $0 [--model MODEL.pt] [--out DIR]" >&2; exit 2 ;;
  esac
  shift
done
mkdir -p "$out/flights"
seeds="100 200"
for s in $seeds; do
  f=$out/flights/lab-test-$s.h5
  [ -f "$f" ] || "$bin/lslam-synth" --log-level warn --preset lab-test --seed "$s" --out "$f"
done
table=$out/tuning.tsv
printf 'kind\tthreshold\tgate_m\tgate_per_m\tseed\tfalse_closures\ttrue_closures\tmap_rms\tdead_reckoning_rms\tratio\n' > "$table"
sweep() {  # kind threshold gate_m gate_per_m
  local kind=$1 t=$2 g=$3 p=$4 key
  key=$([ "$kind" = latent ] && echo latent_threshold || echo template_threshold)
  for s in $seeds; do
    local run=$out/runs/$kind-$t-$g-$p-$s
    rm -rf "$run" "$run-eval"
    "$bin/lslam-run" --log-level warn --view-cells "$kind" --model "$model" --flight "$out/flights/lab-test-$s.h5" \
      --set "view_cells.$key=$t" --set "experience_map.closure_gate_m=$g" --set "experience_map.closure_gate_per_m=$p" \
      --out "$run"
    "$bin/lslam-eval" --log-level warn --run "$run" --flight "$out/flights/lab-test-$s.h5" --out "$run-eval"
    python3 - "$run-eval/report.json" "$kind" "$t" "$g" "$p" "$s" >> "$table" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["runs"][0]
c = r["accepted_closures"]
print("\t".join(sys.argv[2:7] + [str(c["false"]), str(c["true"]), "%.3f" % r["map_error_m"]["rms"],
                 "%.3f" % r["dead_reckoning_error_m"]["rms"], "%.3f" % r["map_rms_vs_dead_reckoning"]]))
PY
  done
}
for g in 0 1 2 3; do
  for p in 0 0.03 0.06; do
    [ "$g" = 0 ] && [ "$p" != 0 ] && continue   # gate off: the rate does not matter
    for t in 0.02 0.04; do sweep latent $t $g $p; done
    sweep template 0.01 $g $p
  done
done
python3 - "$table" > "$out/chosen.txt" <<'PY'
import csv, sys, collections
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
groups = collections.defaultdict(list)
for r in rows:
    groups[(r["kind"], r["threshold"], r["gate_m"], r["gate_per_m"])].append(r)
for kind in ("latent", "template"):
    cands = []
    for key, rs in groups.items():
        if key[0] != kind:
            continue
        false = sum(int(r["false_closures"]) for r in rs)
        ratio = sum(float(r["ratio"]) for r in rs) / len(rs)
        cands.append((false, ratio, key))
    cands.sort()
    false, ratio, key = cands[0]
    print(f"{kind}: threshold {key[1]}, closure_gate_m {key[2]}, closure_gate_per_m {key[3]}: "
          f"{false} false closures on the tuning flights, map RMS {ratio:.2f} x dead reckoning")
PY
column -t "$table"
cat "$out/chosen.txt"
