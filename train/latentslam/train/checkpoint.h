// Training checkpoints: model and optimiser state, progress, the sampling RNG and the resolved
// config, in one libtorch archive written atomically (temporary file, then rename), so a run
// killed at any moment resumes from its last complete checkpoint.
//
// The file is one line, "lslam-checkpoint 1 fnv1a64 <16 hex digits>", then a libtorch archive of
// the state; the digits are the FNV-1a 64 of the archive's bytes. libtorch loads an archive with
// flipped bytes in its tensor data without complaint (the zip's CRCs are not checked), so every
// read verifies the checksum first: a damaged checkpoint is refused, never trained on or
// exported.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "latentslam/train/networks.h"

namespace lslam::train {

struct Progress {
  int64_t step = 0;   // optimiser steps done
  int64_t epoch = 0;  // the epoch in progress
  int64_t batch = 0;  // batches of that epoch done
};

// Bounds on a checkpoint's progress, checked on load (those of train.max_steps and train.epochs).
inline constexpr int64_t kMaxProgressSteps = 1000000000000;  // step and batch: 1e12
inline constexpr int64_t kMaxProgressEpochs = 1000000;       // epoch

void SaveCheckpoint(const std::filesystem::path& path, StateSpaceModel& model, torch::optim::Adam& optimizer,
                    const Progress& progress, const std::string& config_json);

// Restores model, optimiser and torch's default RNG; returns the progress. Throws DataError
// naming the file when it is missing, not a checkpoint, fails its checksum, or its progress is
// out of range (negative, or above the bounds above).
Progress LoadCheckpoint(const std::filesystem::path& path, StateSpaceModel& model, torch::optim::Adam* optimizer,
                        std::string* config_json = nullptr);

// The resolved training config (JSON text) saved in a checkpoint, without loading the weights:
// the model's shapes come from it. Throws DataError naming the file when it is missing, not a
// checkpoint, or fails its checksum.
std::string ReadCheckpointConfig(const std::filesystem::path& path);

// A run folder's checkpoint file: <run_dir>/checkpoints/checkpoint.pt.
std::filesystem::path CheckpointPath(const std::filesystem::path& run_dir);

}  // namespace lslam::train
