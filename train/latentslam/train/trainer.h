// The training loop: Adam on the free energy, gradient clipping, validation each epoch,
// atomic checkpoints every N steps, resume after a kill, a stop on NaN/Inf, a progress line,
// metrics.jsonl, and at the end the exported model.pt and the loss and reconstruction PNGs.
#pragma once

#include <chrono>
#include <filesystem>

#include "latentslam/train/distributed.h"
#include "latentslam/train/train_config.h"

namespace lslam::train {

struct TrainSummary {
  int64_t steps = 0;
  int64_t epochs = 0;
  double first_val_free_energy = 0;  // after the first epoch (of this invocation)
  double last_val_free_energy = 0;
  double frames_per_s = 0;  // training frames (batch x length) per second of stepping
  double data_wait_s = 0;   // time the loop waited for batches
  double seconds = 0;
  std::filesystem::path model;  // the exported model.pt
};

// Trains into `run_dir` (config.json, metrics.jsonl, checkpoints/checkpoint.pt, model.pt,
// loss.png, reconstructions.png). With `resume`, training continues from the run's checkpoint;
// `config` is then the run's own config.json (with any overrides, e.g. more epochs) and is
// written back as the run's config. A run stopped before its first checkpoint is trained from
// the start.
//
// With a distributed `world` (torchrun), every rank calls Train with the same arguments: each
// steps on its shard of every global batch (train.batch_size, divisible by the world size), the
// gradients are averaged through a Gloo process group, and only rank 0 writes to `run_dir`. A
// collective that gets no answer within `timeout` (a rank died) stops the run with an error.
TrainSummary Train(const TrainConfig& config, const std::filesystem::path& run_dir, bool resume,
                   const World& world = {}, std::chrono::milliseconds timeout = std::chrono::minutes(5));

// With data.stream every flight keeps its file open for the whole run: raises the soft open-file
// limit to the hard one, and throws ConfigError naming data.stream and the limit when the flights
// (plus a margin of 64 for libraries, logs and checkpoints) are more. Train checks it first;
// lslam-train --check too. Nothing without data.stream.
void CheckOpenFiles(const TrainConfig& config);

// (ExportCheckpoint is in export.h, CheckpointPath in checkpoint.h.)

}  // namespace lslam::train
