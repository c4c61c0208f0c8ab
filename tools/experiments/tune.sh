#!/usr/bin/env bash
# Chooses the back end's thresholds on the tuning flights only (docs/RESULTS.md, "Flights"):
#   - lab-test, seeds 100 and 200, and seeds 101-103 with lab-eval-drift's large-drift odometry;
#   - lab-tune-1 ... -5 (other routes, heights and speeds; lab-tune-2 and -4 through re-stocked
#     shelves) and lab-tune-drift-1 ... -3 (other routes with the large-drift odometry).
# For each kind of view cells it sweeps the match threshold, the latent cells' uncertainty limit
# and the experience map's odometry gate (off; 1 m; 2 m; 1 m + 0.1 or 0.2 m per metre flown,
# needing 3 agreeing candidates, which may have to span a turn, in a row or chained through the
# candidates of the last 10 m; the chain with no bound on the distance; the fixed gates with and
# without a 45 degree heading gate) and the relaxation (RatSLAM's, or least squares with its
# links weighed by length, closures as 0.1 m), with a 3 m minimum loop; maps every tuning flight
# and evaluates it. It picks the setting with the fewest wrong loop closures over all flights:
# false (> 2 m off in ground truth) or unclear (1-2 m off: not the place either, and relaxation
# pulls the map by it), counted with a margin: at the setting's threshold and at the neighbouring
# thresholds of the sweep, whichever has most (a setting that is clean only at one threshold is on
# an edge); among those, the lowest mean map RMS relative to dead reckoning (2,080 runs, 32 min on
# 2 cores).
# --back-end sweeps the back end instead, the view cells at the defaults (latent 0.04 with the
# uncertainty limit 0.125, templates 0.01) and least squares on: the solver (Gauss-Newton; Ceres
# with Cauchy's loss on closures at 0.3 or 1 m), experiences following the platform (off; a new
# one past 1 m or 30 degrees) and gates that admit more candidates (the default chain of 3 through
# 90 degrees; through 45; 2 through 45), by the same rule (468 runs, 23 min beside another sweep).
#   tools/experiments/tune.sh [--model MODEL.pt] [--out DIR] [--jobs N] [--back-end]
# Writes the table (DIR/tuning.tsv, one row per setting and flight) and the chosen settings
# (DIR/chosen.txt), and prints both. Build first. N runs at a time (2).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
export bin=${LSLAM_BUILD_DIR:-$root/build}/apps
out=$root/tuning-output
export model=$root/data/models/lab/model.pt
jobs=2
grid=view_cells
while [ $# -gt 0 ]; do
  case "$1" in
    --model) model=$(realpath "$2"); shift ;;
    --out) out=$2; shift ;;
    --jobs) jobs=$2; shift ;;
    --back-end) grid=back_end ;;
    *) echo "usage: $0 [--model MODEL.pt] [--out DIR] [--jobs N] [--back-end]" >&2; exit 2 ;;
  esac
  shift
done
export out
rm -rf "$out/rows"  # one row file per run of this sweep; runs of an earlier grid must not mix in
mkdir -p "$out/flights" "$out/rows"
flights="lab-test-100 lab-test-200 lab-test-drift-101 lab-test-drift-102 lab-test-drift-103
         lab-tune-1 lab-tune-2 lab-tune-3 lab-tune-4 lab-tune-5 lab-tune-drift-1 lab-tune-drift-2 lab-tune-drift-3"
# lab-test's drift flights take lab-eval-drift's odometry (its route and seed stay held out).
drift=$(python3 -c 'import json, sys
print(" ".join(f"--set odometry.{k}={v}" for k, v in json.load(open(sys.argv[1]))["odometry"].items()))' \
  "$root/configs/synth/lab-eval-drift.json")
for f in $flights; do
  [ -f "$out/flights/$f.h5" ] && continue
  case "$f" in
    lab-test-drift-*) args="--preset lab-test --seed ${f##*-} $drift" ;;
    lab-test-*) args="--preset lab-test --seed ${f##*-}" ;;
    *) args="--preset $f" ;;
  esac
  # shellcheck disable=SC2086
  "$bin/lslam-synth" --log-level warn $args --out "$out/flights/$f.h5.tmp" && mv "$out/flights/$f.h5.tmp" "$out/flights/$f.h5"
done
# One setting on one flight: kind threshold gate_m gate_per_m sequence turn_deg window_m
# least_squares max_uncertainty yaw_deg solver closure_loss_m new_experience_m new_experience_deg
# flight.
one() {
  local kind=$1 t=$2 gate=$3 per=$4 seq=$5 turn=$6 window=$7 ls=$8 u=$9 yaw=${10} solver=${11} loss=${12}
  local follow_m=${13} follow_deg=${14} f=${15} key name run
  key=$([ "$kind" = latent ] && echo latent_threshold || echo template_threshold)
  name=$kind-$t-$gate-$per-$seq-$turn-$window-$ls-$u-$yaw-$solver-$loss-$follow_m-$follow_deg-$f
  run=$out/runs/$name
  rm -rf "$run" "$run-eval"
  "$bin/lslam-run" --log-level warn --view-cells "$kind" --model "$model" --flight "$out/flights/$f.h5" \
    --set "view_cells.$key=$t" --set view_cells.latent_max_uncertainty="$u" \
    --set experience_map.closure_min_loop_m=3 --set experience_map.closure_gate_m="$gate" \
    --set experience_map.closure_gate_per_m="$per" --set experience_map.closure_sequence="$seq" \
    --set experience_map.closure_sequence_turn_deg="$turn" \
    --set experience_map.closure_sequence_window_m="$window" \
    --set experience_map.least_squares_iterations="$ls" \
    --set experience_map.closure_gate_yaw_deg="$yaw" --set experience_map.least_squares_solver="$solver" \
    --set experience_map.least_squares_closure_loss_m="$loss" --set experience_map.new_experience_m="$follow_m" \
    --set experience_map.new_experience_deg="$follow_deg" --out "$run"
  "$bin/lslam-eval" --log-level warn --run "$run" --flight "$out/flights/$f.h5" --out "$run-eval"
  python3 - "$run-eval/report.json" "$@" > "$out/rows/$name.tsv" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["runs"][0]
c = r["accepted_closures"]
print("\t".join(sys.argv[2:17] + [str(c["false"]), str(c["unclear"]), str(c["true"]), "%.3f" % r["map_error_m"]["rms"],
                 "%.3f" % r["dead_reckoning_error_m"]["rms"], "%.3f" % r["map_rms_vs_dead_reckoning"],
                 "%.3f" % r["shape_error_m"]["map"], "%.3f" % r["node_error_m"]["rms"], "%.3f" % r["offset_m"]["p95"]]))
PY
}
export -f one
view_cells_grid() {
  # Gates (gate_m, per_m, sequence, turn_deg, window_m, yaw_deg): off; 1 m; 2 m; 1 m growing by
  # 0.1 or 0.2 m per metre flown, needing 3 agreeing candidates, through a turn of 0, 45 or 90
  # degrees, in a row (window 0) or chained through the last 10 m; and 10 m per metre, chained
  # (no bound: the chain alone decides, however far odometry has drifted). The heading gate (45
  # degrees, or 180: off) only acts where the gate is on. Each with RatSLAM's relaxation (least
  # squares 0) and with 10 least-squares iterations (Gauss-Newton; the back end's other parts at
  # their defaults, off).
  for g in 0,0,1,0,0,180 1,0,1,0,0,180 1,0,1,0,0,45 2,0,1,0,0,180 2,0,1,0,0,45 1,0.1,3,0,0,180 \
           1,0.1,3,45,0,180 1,0.1,3,90,0,180 1,0.2,3,45,0,180 1,0.2,3,90,0,180 \
           1,0.1,3,45,10,180 1,0.1,3,90,10,180 1,0.2,3,45,10,180 1,0.2,3,90,10,180 \
           1,10,3,45,10,180 1,10,3,90,10,180; do
    IFS=, read -r gate per seq turn window yaw <<< "$g"
    for ls in 0 10; do
      for f in $flights; do
        for t in 0.04 0.05; do
          for u in 0 0.125; do echo "latent $t $gate $per $seq $turn $window $ls $u $yaw gauss_newton 0 0 0 $f"; done
        done
        echo "template 0.01 $gate $per $seq $turn $window $ls 0 $yaw gauss_newton 0 0 0 $f"
      done
    done
  done
}
back_end_grid() {
  for g in 1,10,3,90,10,180 1,10,3,45,10,180 1,10,2,45,10,180; do
    IFS=, read -r gate per seq turn window yaw <<< "$g"
    for b in gauss_newton,0 ceres,0.3 ceres,1; do
      IFS=, read -r solver loss <<< "$b"
      for follow in "0 0" "1 30"; do
        for f in $flights; do
          echo "latent 0.04 $gate $per $seq $turn $window 10 0.125 $yaw $solver $loss $follow $f"
          echo "template 0.01 $gate $per $seq $turn $window 10 0 $yaw $solver $loss $follow $f"
        done
      done
    done
  done
}
"${grid}_grid" | xargs -P "$jobs" -L 1 bash -c 'one "$@"' _
table=$out/tuning.tsv
{
  printf 'kind\tthreshold\tgate_m\tgate_per_m\tsequence\tturn_deg\twindow_m\tleast_squares\tmax_uncertainty\tyaw_deg\tsolver\tclosure_loss_m\tnew_experience_m\tnew_experience_deg\tflight\tfalse_closures\tunclear_closures\ttrue_closures\tmap_rms\tdead_reckoning_rms\tratio\tshape_rms\tnode_rms\toffset_p95\n'
  sort "$out"/rows/*.tsv
} > "$table"
python3 - "$table" > "$out/chosen.txt" <<'PY'
import csv, sys, collections
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
keys = ("kind", "threshold", "gate_m", "gate_per_m", "sequence", "turn_deg", "window_m", "least_squares",
        "max_uncertainty", "yaw_deg", "solver", "closure_loss_m", "new_experience_m", "new_experience_deg")
groups = collections.defaultdict(list)
for r in rows:
    groups[tuple(r[k] for k in keys)].append(r)
wrong = {key: sum(int(r["false_closures"]) + int(r["unclear_closures"]) for r in rs) for key, rs in groups.items()}
for kind in sorted({k[0] for k in groups}):
    thresholds = sorted({float(k[1]) for k in groups if k[0] == kind})
    def margin(key):  # the most wrong closures at this threshold and its neighbours in the sweep
        i = thresholds.index(float(key[1]))
        near = {f"{t:g}" for t in thresholds[max(i - 1, 0):i + 2]}
        return max(w for k, w in wrong.items() if k[0] == kind and k[1] in near and k[2:] == key[2:])
    # Mean ratios within 0.01 are a tie, broken by the lower offsets' 95th percentile (nodes along
    # every stretch flown), then by the setting.
    mean = lambda rs, c: sum(float(r[c]) for r in rs) / len(rs)
    cands = sorted((margin(key), wrong[key], round(mean(rs, "ratio"), 2), mean(rs, "offset_p95"), key)
                   for key, rs in groups.items() if key[0] == kind)
    worst, w, _, _, key = cands[0]
    ratio = mean(groups[key], "ratio")
    f = sum(int(r["false_closures"]) for r in groups[key])
    print(f"{kind}: threshold {key[1]}, closure_gate_m {key[2]}, closure_gate_per_m {key[3]}, "
          f"closure_sequence {key[4]}, closure_sequence_turn_deg {key[5]}, closure_sequence_window_m {key[6]}, "
          f"least_squares_iterations {key[7]}, latent_max_uncertainty {key[8]}, "
          f"closure_gate_yaw_deg {key[9]}, least_squares_solver {key[10]}, least_squares_closure_loss_m {key[11]}, "
          f"new_experience_m {key[12]}, new_experience_deg {key[13]} (closure_min_loop_m 3): {w} wrong closures "
          f"({f} false) on the {len(groups[key])} tuning flights ({worst} at the neighbouring thresholds), "
          f"map RMS {ratio:.3f} x dead reckoning on average (shape {mean(groups[key], 'shape_rms'):.2f} m, nodes "
          f"{mean(groups[key], 'node_rms'):.2f} m, offsets' 95th percentile {mean(groups[key], 'offset_p95'):.2f} m)")
PY
column -t "$table"
cat "$out/chosen.txt"
