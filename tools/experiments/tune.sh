#!/usr/bin/env bash
# Chooses the back end's thresholds on the tuning flights only (docs/RESULTS.md, "Flights"): the
# lab-test route with its own odometry (seeds 100 and 200) and with the large-drift odometry of
# docs/synth.md (seeds 101, 102 and 103, taken in order). For each kind of view cells it sweeps
# the match threshold and the experience map's closure rules (minimum loop, odometry gate, the
# gate's growth per metre and the sequence it then needs), maps every tuning flight, evaluates
# it, and picks the setting with the fewest false loop closures over all of them and, among
# those, the lowest mean map RMS relative to dead reckoning.
#   tools/experiments/tune.sh [--model MODEL.pt] [--out DIR] [--uncertainty]
# Prints the table (DIR/tuning.tsv) and the chosen settings (DIR/chosen.txt). Build first.
# --uncertainty sweeps instead the latent cells' uncertainty limit (view_cells.
# latent_max_uncertainty: off, 0.125, 0.13) with thresholds 0.04 and 0.05, a 3 m minimum loop and
# the gates off, 1 m, 2 m and 1 m + 0.1 m per metre needing 3 (DIR/uncertainty.tsv, chosen.txt).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${LSLAM_BUILD_DIR:-$root/build}/apps
out=$root/tuning-output
model=$root/data/models/lab/model.pt
uncertainty=0
while [ $# -gt 0 ]; do
  case "$1" in
    --model) model=$(realpath "$2"); shift ;;
    --out) out=$2; shift ;;
    --uncertainty) uncertainty=1 ;;
    *) echo "usage: $0 [--model MODEL.pt] [--out DIR] [--uncertainty]" >&2; exit 2 ;;
  esac
  shift
done
mkdir -p "$out/flights"
flights="lab-test-100 lab-test-200 lab-test-drift-101 lab-test-drift-102 lab-test-drift-103"
# The drift flights' odometry is lab-eval-drift's (its route and seed stay held out).
drift=$(python3 -c 'import json, sys
print(" ".join(f"--set odometry.{k}={v}" for k, v in json.load(open(sys.argv[1]))["odometry"].items()))' \
  "$root/configs/synth/lab-eval-drift.json")
for f in $flights; do
  [ -f "$out/flights/$f.h5" ] && continue
  odometry=""
  case "$f" in lab-test-drift-*) odometry=$drift ;; esac
  # shellcheck disable=SC2086
  "$bin/lslam-synth" --log-level warn --preset lab-test --seed "${f##*-}" $odometry --out "$out/flights/$f.h5"
done
table=$out/$([ $uncertainty = 1 ] && echo uncertainty || echo tuning).tsv
printf 'kind\tthreshold\tmin_loop_m\tgate_m\tgate_per_m\tsequence\tmax_uncertainty\tflight\tfalse_closures\ttrue_closures\tmap_rms\tdead_reckoning_rms\tratio\n' > "$table"
sweep() {  # kind threshold min_loop_m gate_m gate_per_m sequence [max_uncertainty]
  local kind=$1 t=$2 u=${7:-0} key
  key=$([ "$kind" = latent ] && echo latent_threshold || echo template_threshold)
  set -- "$1" "$2" "$3" "$4" "$5" "$6" "$u"
  for f in $flights; do
    local run=$out/runs/$kind-$t-$3-$4-$5-$6-$u-$f
    rm -rf "$run" "$run-eval"
    "$bin/lslam-run" --log-level warn --view-cells "$kind" --model "$model" --flight "$out/flights/$f.h5" \
      --set "view_cells.$key=$t" --set "experience_map.closure_min_loop_m=$3" --set "experience_map.closure_gate_m=$4" \
      --set "experience_map.closure_gate_per_m=$5" --set "experience_map.closure_sequence=$6" \
      --set "view_cells.latent_max_uncertainty=$u" --out "$run"
    "$bin/lslam-eval" --log-level warn --run "$run" --flight "$out/flights/$f.h5" --out "$run-eval"
    python3 - "$run-eval/report.json" "$@" "$f" >> "$table" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["runs"][0]
c = r["accepted_closures"]
print("\t".join(sys.argv[2:10] + [str(c["false"]), str(c["true"]), "%.3f" % r["map_error_m"]["rms"],
                 "%.3f" % r["dead_reckoning_error_m"]["rms"], "%.3f" % r["map_rms_vs_dead_reckoning"]]))
PY
  done
}
# Gate settings: off; 1 or 2 m; 1 m growing by 0.1 m per metre flown, needing 1, 3 or 5 agreeing
# candidates beyond the first metre.
if [ $uncertainty = 1 ]; then
  for g in 0,0,1 1,0,1 2,0,1 1,0.1,3; do
    IFS=, read -r gate_m per_m sequence <<< "$g"
    for t in 0.04 0.05; do
      for u in 0 0.125 0.13; do sweep latent $t 3 $gate_m $per_m $sequence $u; done
    done
  done
else
  gates="0,0,1 1,0,1 2,0,1 1,0.1,1 1,0.1,3 1,0.1,5"
  for min_loop in 0 3; do
    for g in $gates; do
      IFS=, read -r gate_m per_m sequence <<< "$g"
      for t in 0.03 0.04; do sweep latent $t $min_loop $gate_m $per_m $sequence; done
      sweep template 0.01 $min_loop $gate_m $per_m $sequence
    done
  done
fi
python3 - "$table" > "$out/chosen.txt" <<'PY'
import csv, sys, collections
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
keys = ("kind", "threshold", "min_loop_m", "gate_m", "gate_per_m", "sequence", "max_uncertainty")
groups = collections.defaultdict(list)
for r in rows:
    groups[tuple(r[k] for k in keys)].append(r)
for kind in sorted({k[0] for k in groups}):
    cands = sorted((sum(int(r["false_closures"]) for r in rs), sum(float(r["ratio"]) for r in rs) / len(rs), key)
                   for key, rs in groups.items() if key[0] == kind)
    false, ratio, key = cands[0]
    print(f"{kind}: threshold {key[1]}, closure_min_loop_m {key[2]}, closure_gate_m {key[3]}, "
          f"closure_gate_per_m {key[4]}, closure_sequence {key[5]}, latent_max_uncertainty {key[6]}: "
          f"{false} false closures on the tuning flights, "
          f"map RMS {ratio:.2f} x dead reckoning on average")
PY
column -t "$table"
cat "$out/chosen.txt"
