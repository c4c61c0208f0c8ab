#!/usr/bin/env bash
# A long run of lslam-run (default 100,000 frames, about 2.8 hours of flight at 10 Hz): memory
# and per-frame latency per 10,000 frames, to see whether either grows with the run.
#   tools/bench/long_run.sh OUT [FRAMES] [-- lslam-run options...]
# Generates OUT/long-FRAMES.h5 (lab-test's warehouse and route, FRAMES long) unless it is there,
# runs lslam-run on it (1 thread, the shipped model, the defaults plus the options given) while
# sampling its resident memory and the rows frames.jsonl has reached every 0.2 s, then writes
# OUT/long_run.json and prints a table per 10,000 frames: peak RSS, p50 / p99 / max of the total
# per-frame time, view cells, experiences and loop closures so far.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}
out=$(realpath -m "${1:?usage: long_run.sh OUT [FRAMES] [-- lslam-run options]}")
frames=${2:-100000}
shift $(( $# >= 2 ? 2 : 1 ))
[ "${1:-}" != "--" ] || shift
mkdir -p "$out"
flight=$out/long-$frames.h5
[ -f "$flight" ] || "$build/apps/lslam-synth" --log-level warn --preset lab-test --set "frames=$frames" --out "$flight"

run=$out/run-$frames
rm -rf "$run"
mkdir -p "$run"
samples=$out/rss-$frames.tsv
"$build/apps/lslam-run" --log-level warn --flight "$flight" --out "$run" "$@" &
pid=$!
: > "$samples"
while kill -0 "$pid" 2> /dev/null; do
  rss=$(awk '/^VmRSS/ {print $2}' "/proc/$pid/status" 2> /dev/null || true)
  # frames.jsonl streams into a temporary until the run commits it.
  rows=$(cat "$run"/frames.jsonl.tmp-* 2> /dev/null | wc -l || true)
  [ -z "$rss" ] || printf '%s\t%s\n' "$rows" "$rss" >> "$samples"
  sleep 0.2
done
wait "$pid"

/usr/bin/python3 - "$run/frames.jsonl" "$samples" "$out/long_run.json" << 'EOF'
import json, sys
import numpy as np

rows = [json.loads(line) for line in open(sys.argv[1])]
samples = np.loadtxt(sys.argv[2], ndmin=2)
stage = {k: np.array([r["ms"][k] for r in rows]) for k in ("view_cells", "pose_cells", "experience_map", "total")}
total = stage["total"]
cells = np.array([r["view_cell"] for r in rows])
exps = np.array([r["experience"] for r in rows])
closures = np.cumsum([r["loop_closure"] for r in rows])
step, table = 10000, []
for start in range(0, len(rows), step):
    end = min(start + step, len(rows))
    t = total[start:end]
    rss = samples[(samples[:, 0] > start) & (samples[:, 0] <= end), 1]
    table.append({"frames": [start, end], "p50_ms": float(np.percentile(t, 50)),
                  "p99_ms": float(np.percentile(t, 99)), "max_ms": float(t.max()),
                  "stage_p99_ms": {k: float(np.percentile(v[start:end], 99)) for k, v in stage.items()},
                  "peak_rss_mib": float(rss.max() / 1024) if len(rss) else None,
                  "view_cells": int(cells[:end].max() + 1), "experiences": int(exps[:end].max() + 1),
                  "loop_closures": int(closures[end - 1])})
json.dump({"frames": len(rows), "per_10k": table}, open(sys.argv[3], "w"), indent=1)
print("| frames | peak RSS (MiB) | total ms p50 / p99 / max | view cells | experiences | loop closures |")
print("|---|---|---|---|---|---|")
for w in table:
    rss = "-" if w["peak_rss_mib"] is None else "%.0f" % w["peak_rss_mib"]
    print("| %d-%d | %s | %.3f / %.3f / %.2f | %d | %d | %d |" % (w["frames"][0], w["frames"][1], rss, w["p50_ms"],
          w["p99_ms"], w["max_ms"], w["view_cells"], w["experiences"], w["loop_closures"]))
EOF
