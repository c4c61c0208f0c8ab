#!/usr/bin/env bash
# Runs the benchmarks side by side with their alternatives and writes JSON results and a Markdown
# summary into OUT (default bench-output/). Build first (tools/build.sh). About 22 minutes here, 8
# of them building the 1e6-cell graph index of view_cells_bench.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}
out=$(realpath -m "${1:-$root/bench-output}")
python=/usr/bin/python3   # Debian's, with python3-torch
mkdir -p "$out"
model=$root/data/models/lab/model.pt

for b in render_bench view_cells_bench posterior_bench slam_core_bench peak_bench; do
  "$build/tools/bench/$b" --benchmark_out="$out/$b.json" --benchmark_out_format=json >/dev/null
done
# Training throughput, same model, batch 32 x 10, 1 and 2 threads: C++ trainer vs Python reference.
for i in 1 2; do
  [ -f "$out/lab-train-$i.h5" ] || "$build/apps/lslam-synth" --log-level warn --preset lab-train-$i --out "$out/lab-train-$i.h5"
done
# The C++ trainer in its default compute format (channels-last fp32), in plain NCHW, and in bf16.
for t in 1 2; do
  for v in default:channels_last:fp32 contiguous:contiguous:fp32 bf16:channels_last:bf16; do
    IFS=: read -r name layout precision <<< "$v"
    rm -rf "$out/train-$t"
    "$build/apps/lslam-train" --log-level warn --threads $t --data "$out"/lab-train-{1,2}.h5 --out "$out/train-$t" \
      --set train.max_steps=10 --set train.log_every=5 --set train.observation_std=0.5 \
      --set "train.memory_format=$layout" --set "train.precision=$precision"
    tail -n 2 "$out/train-$t/metrics.jsonl" | head -n 1 > "$out/cpp_train_${t}_$name.json"
  done
  "$python" "$root/tools/bench/python_reference.py" $t "$model" > "$out/python_reference_$t.json"
done
# The default format with the flights streamed from disk (data.stream) instead of held in memory.
rm -rf "$out/train-stream"
"$build/apps/lslam-train" --log-level warn --threads 2 --data "$out"/lab-train-{1,2}.h5 --out "$out/train-stream" \
  --set train.max_steps=10 --set train.log_every=5 --set train.observation_std=0.5 --set data.stream=true
tail -n 2 "$out/train-stream/metrics.jsonl" | head -n 1 > "$out/cpp_train_2_stream.json"

# Distributed training: 1 process x 2 threads vs 2 processes x 1 thread, and the projection.
"$root/tools/bench/scaling.sh" "$out" > /dev/null 2>&1

# The whole runtime per frame on lab-test (seed 100), 1 thread, latent view cells: the native
# posterior step, the same with its encoder in bf16, and the libtorch one.
[ -f "$out/lab-test.h5" ] || "$build/apps/lslam-synth" --log-level warn --preset lab-test --out "$out/lab-test.h5"
for backend in native native_bf16 libtorch; do
  rm -rf "$out/run-$backend"
  "$build/apps/lslam-run" --log-level warn --flight "$out/lab-test.h5" --set view_cells.posterior=$backend \
    --out "$out/run-$backend"
done
latency() {  # run folder -> "p50 / p95 / max" of the total per-frame time, ms
  "$python" -c 'import json, sys
t = json.load(open(sys.argv[1]))["latency_ms"]["total"]
print("%.3f / %.3f / %.3f (%.0f frames/s at p50)" % (t["p50"], t["p95"], t["max"], 1000 / t["p50"]))' "$1/summary.json"
}

# Peak memory: lslam-run over a 10,000-frame flight (and over its first 1,000 frames, to see what
# grows with frames), and training at the default batch on two lab flights.
[ -f "$out/long.h5" ] || "$build/apps/lslam-synth" --log-level warn --preset lab-test --set frames=10000 --out "$out/long.h5"
rss() { /usr/bin/time -f %M "$@" 2>&1 >/dev/null | tail -n 1; }
rm -rf "$out/long-run" "$out/long-run-1k" "$out/rss-train" "$out/rss-train-stream"
rss_run=$(rss "$build/apps/lslam-run" --log-level off --flight "$out/long.h5" --out "$out/long-run")
rss_run_1k=$(rss "$build/apps/lslam-run" --log-level off --max-frames 1000 --flight "$out/long.h5" --out "$out/long-run-1k")
rss_train=$(rss "$build/apps/lslam-train" --log-level off --threads 2 --data "$out"/lab-train-{1,2}.h5 --out "$out/rss-train" \
  --set train.max_steps=3)
rss_train_stream=$(rss "$build/apps/lslam-train" --log-level off --threads 2 --data "$out"/lab-train-{1,2}.h5 \
  --out "$out/rss-train-stream" --set train.max_steps=3 --set data.stream=true)
printf '{"lslam_run_10000_frames_kib": %s, "lslam_run_1000_frames_kib": %s, "lslam_train_2_flights_kib": %s, "lslam_train_2_flights_streamed_kib": %s}\n' \
  "$rss_run" "$rss_run_1k" "$rss_train" "$rss_train_stream" > "$out/memory.json"

num() { grep -o "\"$2\": *[0-9.e+-]*" "$1" | head -n 1 | sed 's/.*: *//'; }
bench() { grep -A12 "\"name\": \"$2\"" "$1" | grep -o '"real_time": *[0-9.e+-]*' | head -n 1 | sed 's/.*: *//'; }
{
  echo "| measure | C++ | alternative |"
  echo "|---|---|---|"
  for t in 1 2; do
    echo "| training frames/s, $t thread(s): fp32 NCHW | $(num "$out/cpp_train_${t}_contiguous.json" frames_per_s) | Python reference $(num "$out/python_reference_$t.json" train_frames_per_s) |"
    echo "| training frames/s, $t thread(s): fp32 channels-last (C++ default) | $(num "$out/cpp_train_${t}_default.json" frames_per_s) | Python channels-last $(num "$out/python_reference_$t.json" train_frames_per_s_channels_last) |"
    echo "| training frames/s, $t thread(s): bf16 channels-last | $(num "$out/cpp_train_${t}_bf16.json" frames_per_s) | Python channels-last bf16 autocast $(num "$out/python_reference_$t.json" train_frames_per_s_channels_last_bf16) |"
  done
  echo "| training frames/s, 2 threads, channels-last fp32, flights streamed (data.stream) | $(num "$out/cpp_train_2_stream.json" frames_per_s) | in memory: the default row above |"
  echo "| posterior step ms (160x120 frame incl. preprocessing, 1 thread), native | $(bench "$out/posterior_bench.json" "BM_PosteriorEncode/160/1/0/min_time:2.000") | Python jit $(num "$out/python_reference_1.json" jit_step_ms_p50), optimised $(num "$out/python_reference_1.json" jit_optimized_step_ms_p50), eager $(num "$out/python_reference_1.json" eager_step_ms_p50) (64x64 input, no preprocessing) |"
  echo "| posterior step ms, the same through libtorch | $(bench "$out/posterior_bench.json" "BM_PosteriorEncode/160/1/1/min_time:2.000") | |"
  echo "| posterior step ms, native with the encoder in bf16 | $(bench "$out/posterior_bench.json" "BM_PosteriorEncode/160/1/2/min_time:2.000") | |"
  echo "| preprocessing alone ms (160x120 -> 3x64x64) | $(bench "$out/posterior_bench.json" "BM_PosteriorPreprocess/min_time:1.000") | |"
  echo "| lslam-run total ms per frame p50 / p95 / max, lab-test, 1 thread, native | $(latency "$out/run-native") | libtorch step: $(latency "$out/run-libtorch") |"
  echo "| the same, native step with its encoder in bf16 | $(latency "$out/run-native_bf16") | |"
  echo "| one core's fp32 peak, GFLOP/s (12 AVX-512 FMA chains) | $(grep -o '"GFLOP/s": *[0-9.e+-]*' "$out/peak_bench.json" | head -n 1 | sed 's/.*: *//' | awk '{printf "%.1f", $1}') | |"
  echo "| render ms per 160x120 frame | $(bench "$out/render_bench.json" "BM_RenderLabTest/160/min_time:3.000") | |"
  echo "| latent match ms at 1e6 cells | $(bench "$out/view_cells_bench.json" "BM_LatentMatch/1000000") | |"
  echo "| nearest of 1e6 cells (64-d) ms: exact / HNSW graph, ef 64 / ef 256 | $(bench "$out/view_cells_bench.json" "BM_CellSearch/1000000/0") / $(bench "$out/view_cells_bench.json" "BM_CellSearch/1000000/64") / $(bench "$out/view_cells_bench.json" "BM_CellSearch/1000000/256") | recall@1 of revisits in view_cells_bench.json |"
  echo "| pose-cell step ms, 21x21x36 | $(bench "$out/slam_core_bench.json" "BM_PoseCellsStep/21") | |"
  echo "| relaxation ms per iteration, 1e5 experiences | $(bench "$out/slam_core_bench.json" "BM_ExperienceMapRelax/100000") | |"
  echo "| peak RSS KiB, lslam-run 10,000 / 1,000 frames | $rss_run / $rss_run_1k | |"
  echo "| peak RSS KiB, lslam-train default batch, 2 flights | $rss_train | streamed: $rss_train_stream |"
  echo
  echo "Parameters: Python reference $(num "$out/python_reference_1.json" parameters)."
  echo
  echo "Distributed training (tools/bench/scaling.sh):"
  echo
  cat "$out/scaling.md"
} > "$out/summary.md"
cat "$out/summary.md"
