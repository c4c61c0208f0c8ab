#!/usr/bin/env bash
# Distributed training on this machine: 1 process x 2 threads against 2 processes x 1 thread
# under torchrun (tools/lslam-torchrun), with the default model and batch 32 x 10 on two lab
# flights; then the paper's schedule projected onto N machines of this kind from the measured
# compute and communication. Writes OUT/scaling.json and OUT/scaling.md. About 3 minutes here.
#   tools/bench/scaling.sh [OUT]   (run.sh calls it)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}
out=$(realpath -m "${1:-$root/bench-output}")
python=/usr/bin/python3
steps=${LSLAM_SCALING_STEPS:-30}
mkdir -p "$out"
for i in 1 2; do
  [ -f "$out/lab-train-$i.h5" ] || "$build/apps/lslam-synth" --log-level warn --preset lab-train-$i --out "$out/lab-train-$i.h5"
done
train() {  # train RUN_DIR [extra args...]: steps of the default model on two lab flights
  local run=$1; shift
  rm -rf "$run"
  "$@" --log-level warn --data "$out"/lab-train-{1,2}.h5 --out "$run" \
    --set train.max_steps="$steps" --set train.log_every=5 --set train.observation_std=0.5 --set train.val_windows=32
}
port=$("$python" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
train "$out/scale-1x2" "$build/apps/lslam-train" --threads 2
train "$out/scale-2x1" "$root/tools/lslam-torchrun" --no_python --nproc_per_node=2 --master_port="$port" \
  "$build/apps/lslam-train" --threads 1
# Throughput of one machine (1 process x 2 threads) at smaller per-machine batches: what each
# machine computes when the global batch of 32 is split over N of them.
for b in 4 8 16; do
  train "$out/scale-batch-$b" "$build/apps/lslam-train" --threads 2 --set train.batch_size=$b
done

"$python" - "$out" <<'EOF'
import json, sys
out = sys.argv[1]

def steady(run):
    """Mean of the log rows after the first (warm-up) window."""
    rows = [json.loads(l) for l in open(f"{out}/{run}/metrics.jsonl") if '"val_free_energy"' not in l]
    rows = rows[1:] or rows
    keys = ("frames_per_s", "comm_ms", "allreduce_bytes")
    return {k: sum(r[k] for r in rows) / len(rows) for k in keys if k in rows[0]}

one, two = steady("scale-1x2"), steady("scale-2x1")
frames_per_step = 32 * 10
step_ms_two = 1000 * frames_per_step / two["frames_per_s"]
per_machine = {32: one["frames_per_s"]}
for b in (4, 8, 16):
    per_machine[b] = steady(f"scale-batch-{b}")["frames_per_s"]

# The paper's schedule: 500 epochs of about 7,500 frames (REFERENCE.md), global batch 32 x 10.
frames = 500 * 7500
steps = frames / frames_per_step
grad_bytes = two["allreduce_bytes"]
networks = {"10 GbE": 1.25e9, "1 GbE": 0.125e9}
latency_s = 50e-6  # per message hop, a switched Ethernet LAN
rows = []
for n in (1, 2, 4, 8):
    b = 32 // n
    compute_s = b * 10 / per_machine[b]
    row = {"machines": n, "batch_per_machine": b, "compute_ms": 1000 * compute_s}
    for name, bw in networks.items():
        # Ring all-reduce: each machine sends and receives 2 (N-1)/N of the buffer, in 2 (N-1) hops.
        comm_s = 0.0 if n == 1 else 2 * (n - 1) / n * grad_bytes / bw + 2 * (n - 1) * latency_s
        row[f"comm_ms_{name}"] = 1000 * comm_s
        row[f"hours_{name}"] = steps * (compute_s + comm_s) / 3600
    rows.append(row)

result = {"one_process_two_threads": one, "two_processes_one_thread": two, "step_ms_two_processes": step_ms_two,
          "per_machine_frames_per_s_by_batch": per_machine, "paper_frames": frames, "paper_steps": steps,
          "allreduce_bytes_per_step": grad_bytes, "projection": rows}
json.dump(result, open(f"{out}/scaling.json", "w"), indent=2)

md = []
md.append("| launch | frames/s | communication per step | bytes all-reduced per step |")
md.append("|---|---|---|---|")
md.append(f"| 1 process x 2 threads | {one['frames_per_s']:.0f} | - | - |")
md.append(f"| 2 processes x 1 thread (torchrun, Gloo over loopback) | {two['frames_per_s']:.0f} | "
          f"{two['comm_ms']:.1f} ms of {step_ms_two:.0f} ms | {grad_bytes / 1e6:.2f} MB |")
md.append("")
md.append("One machine (1 process x 2 threads) at the per-machine batch of a split global batch of 32: " +
          ", ".join(f"batch {b}: {per_machine[b]:.0f} frames/s" for b in sorted(per_machine)) + ".")
md.append("")
md.append(f"Projection of the paper's schedule ({frames:,} frames = {steps:,.0f} steps of 32 x 10) onto N machines: "
          "step = (32/N x 10 frames) / (one machine's frames/s at batch 32/N) + ring all-reduce "
          f"(2 (N-1)/N x {grad_bytes / 1e6:.2f} MB / bandwidth + 2 (N-1) x 50 us).")
md.append("")
md.append("| machines | batch per machine | compute per step | comm 10 GbE | hours, 10 GbE | comm 1 GbE | hours, 1 GbE |")
md.append("|---|---|---|---|---|---|---|")
for r in rows:
    md.append(f"| {r['machines']} | {r['batch_per_machine']} | {r['compute_ms']:.0f} ms | {r['comm_ms_10 GbE']:.1f} ms | "
              f"{r['hours_10 GbE']:.2f} | {r['comm_ms_1 GbE']:.1f} ms | {r['hours_1 GbE']:.2f} |")
open(f"{out}/scaling.md", "w").write("\n".join(md) + "\n")
print("\n".join(md))
EOF
