#!/usr/bin/env bash
# Place recognition on real recordings (docs/RESULTS.md, "Real recordings"), latent view cells
# against RatSLAM's pixel templates, each recording split into a tuning and an evaluation part.
# The split is fixed here, before any model is judged on it; choose thresholds and models on the
# tuning parts only.
#   - corridor (../shared/data/real/corridor; Milford 2013): every query frame matched against
#     the reference traversal (recall@1, PR-AUC). Tuning: queries 0-54; evaluation: 55-110.
#   - tum-fr1-rpy (TUM RGB-D freiburg1_rpy, every third frame, 24 s), imported by lslam-import:
#     lslam-eval's loop-closure scoring against the ground truth (a revisit: an earlier pose more
#     than 10 s older within 1 m and 45 degrees of viewing direction; eval config defaults).
#     Tuning: queries stamped 0-17 s; evaluation: 17 s to the end. Also mapped with visual
#     odometry (--motion visual: its odometry is its ground truth), the map scored against the
#     ground truth (lslam-eval's dead reckoning is the flight's odometry, here the ground truth).
#   - euroc-v101 (the first 4.7 s of EuRoC V1_01_easy, 32 frames, the MAV nearly at rest): too
#     short for a revisit; checks the import and the frames without a view. No split.
#   - drone-clip (the lab's drone video, 152 frames, no ground truth): view cells per frame and
#     frames without a view. Tuning: frames 0-75; evaluation: 76-151.
#   tools/experiments/real.sh [--model MODEL.pt] [--out DIR] [--set key=value ...]
# --set passes config overrides to every lslam-run (e.g. view_cells.max_uncertainty=1e9).
# Prints the table (DIR/real.md; DIR/real.tsv) and exits 0 without running when ../shared is
# absent. Build first.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${LSLAM_BUILD_DIR:-$root/build}/apps
data=${LSLAM_REAL_DATA:-$root/../shared/data/real}
out=$root/real-output
model=$root/data/models/lab/model.pt
sets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --model) model=$(realpath "$2"); shift ;;
    --out) out=$2; shift ;;
    --set) sets+=(--set "$2"); shift ;;
    *) echo "usage: $0 [--model MODEL.pt] [--out DIR] [--set key=value ...]" >&2; exit 2 ;;
  esac
  shift
done
if [ ! -d "$data/corridor" ] || [ ! -d "$data/tum-fr1-rpy" ]; then
  echo "real data not found at $data (it sits in ../shared beside the checkout); skipping" >&2
  exit 0
fi
rm -rf "$out" && mkdir -p "$out/flights"
run() { "$bin/lslam-run" --log-level warn --model "$model" "${sets[@]}" "$@"; }

"$bin/lslam-import" --log-level error tum --root "$data/tum-fr1-rpy" --out "$out/flights/tum.h5"
"$bin/lslam-import" --log-level error euroc --root "$data/euroc-v101" --out "$out/flights/euroc.h5"

# The corridor's two query parts, each matched against the whole reference traversal.
for part in tuning evaluation; do
  mkdir -p "$out/corridor-$part"
  first=$([ $part = tuning ] && echo 0 || echo 55)
  last=$([ $part = tuning ] && echo 54 || echo 110)
  for i in $(seq "$first" "$last"); do
    ln -s "$data/corridor/query/$(printf '%07d' "$i").jpg" "$out/corridor-$part/$(printf '%07d' $((i - first))).jpg"
  done
  awk -F, -v a="$first" -v b="$last" 'NR == 1 { print; next } $1 >= a && $1 <= b { printf "%d,%s\n", $1 - a, $2 }' \
    "$data/corridor/ground_truth.csv" > "$out/corridor-$part.csv"
done

for kind in latent template; do
  key=$([ $kind = latent ] && echo latent_threshold || echo template_threshold)
  # Corridor: every reference frame its own cell; queries keep matching the reference cells.
  run --view-cells "$kind" --images "$data/corridor/ref" --set "view_cells.$key=0" --out "$out/$kind-corridor-ref"
  for part in tuning evaluation; do
    run --view-cells "$kind" --images "$out/corridor-$part" --set "view_cells.$key=1" \
      --load-map "$out/$kind-corridor-ref/map.json" --out "$out/$kind-corridor-$part"
    "$bin/lslam-eval" --log-level warn place-recognition --reference-run "$out/$kind-corridor-ref" \
      --query-run "$out/$kind-corridor-$part" --ground-truth "$out/corridor-$part.csv" \
      --out "$out/$kind-corridor-$part.json"
  done
  # TUM: one run, scored per part; and the same frames with visual odometry.
  run --view-cells $kind --flight "$out/flights/tum.h5" --out "$out/$kind-tum"
  run --view-cells $kind --flight "$out/flights/tum.h5" --motion visual --out "$out/$kind-tum-vo"
  run --view-cells $kind --flight "$out/flights/euroc.h5" --out "$out/$kind-euroc"
  run --view-cells $kind --video "$data/drone-clip/dataset_drone.mp4" --crop 160,174,291,218 --out "$out/$kind-clip"
done
"$bin/lslam-eval" --log-level warn --set queries_to_s=17 --run "$out/latent-tum" --run "$out/template-tum" \
  --flight "$out/flights/tum.h5" --out "$out/eval-tum-tuning"
"$bin/lslam-eval" --log-level warn --set queries_from_s=17 --run "$out/latent-tum" --run "$out/template-tum" \
  --flight "$out/flights/tum.h5" --out "$out/eval-tum-evaluation"
"$bin/lslam-eval" --log-level warn --run "$out/latent-tum-vo" --run "$out/template-tum-vo" \
  --flight "$out/flights/tum.h5" --out "$out/eval-tum-vo"
"$bin/lslam-eval" --log-level warn --run "$out/latent-euroc" --run "$out/template-euroc" \
  --flight "$out/flights/euroc.h5" --out "$out/eval-euroc"

python3 - "$out" "$model" <<'EOF'
import json, sys
out, model = sys.argv[1], sys.argv[2]
rows = []  # recording, part, kind, then the scores


def frames(run):
    with open(f"{out}/{run}/frames.jsonl") as f:
        return [json.loads(line) for line in f]


def no_view(fr):
    return sum(r["view_cell"] < 0 for r in fr)


for kind in ("latent", "template"):
    for part in ("tuning", "evaluation"):
        r = json.load(open(f"{out}/{kind}-corridor-{part}.json"))
        fr = frames(f"{kind}-corridor-{part}")
        rows.append(("corridor", part, kind, f"recall@1 {r['recall_at_1']:.3f} ({r['correct_at_1']}/{r['queries']})",
                     f"{r['pr_auc']:.3f}", f"{no_view(fr)} of {len(fr)}"))
    for part in ("tuning", "evaluation"):
        e = next(x for x in json.load(open(f"{out}/eval-tum-{part}/report.json"))["runs"] if x["view_cells"] == kind)
        rows.append(("tum-fr1-rpy", part, kind,
                     f"precision {e['precision']:.2f}, recall {e['recall']:.3f} ({e['true_matches']}/{e['revisits']} revisits)",
                     f"{e['pr_auc']:.3f}", f"{e['frames_without_view']} of {e['frames']} (whole run)"))
    e = next(x for x in json.load(open(f"{out}/eval-tum-vo/report.json"))["runs"] if x["view_cells"] == kind)
    rows.append(("tum-fr1-rpy, visual odometry", "whole", kind,
                 f"map RMS {e['map_error_m']['rms']:.2f} m after rigid alignment, "
                 f"{e['accepted_closures']['true']} / {e['accepted_closures']['false']} true / false closures",
                 f"{e['pr_auc']:.3f}", f"{e['frames_without_view']} of {e['frames']}"))
    e = next(x for x in json.load(open(f"{out}/eval-euroc/report.json"))["runs"] if x["view_cells"] == kind)
    rows.append(("euroc-v101", "whole", kind, f"{e['revisits']} revisits (too short)", "-",
                 f"{e['frames_without_view']} of {e['frames']}"))
    fr = frames(f"{kind}-clip")
    for part, (a, b) in (("tuning", (0, 76)), ("evaluation", (76, len(fr)))):
        p = fr[a:b]
        made = sum(r["new_cell"] for r in p)
        rows.append(("drone-clip", part, kind, f"{made} view cells made in {len(p)} frames ({made / len(p):.2f} per frame)",
                     "-", f"{no_view(p)} of {len(p)}"))
head = ("recording", "part", "view cells", "place recognition", "PR-AUC", "frames without view")
with open(f"{out}/real.tsv", "w") as f:
    for r in (head,) + tuple(rows):
        f.write("\t".join(r) + "\n")
with open(f"{out}/real.md", "w") as f:
    f.write(f"model: {model}\n\n| " + " | ".join(head) + " |\n|" + "---|" * len(head) + "\n")
    for r in sorted(rows, key=lambda r: (r[0], r[1] != "tuning", r[2])):
        f.write("| " + " | ".join(r) + " |\n")
print(open(f"{out}/real.md").read())
EOF
