// Training checkpoints: model and optimiser state, progress, the sampling RNG and the resolved
// config, in one libtorch archive written atomically (temporary file, then rename), so a run
// killed at any moment resumes from its last complete checkpoint.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "latentslam/train/networks.h"

namespace lslam::train {

struct Progress {
  int64_t step = 0;          // optimiser steps done
  int64_t epoch = 0;         // the epoch in progress
  int64_t batch = 0;         // batches of that epoch done
};

void SaveCheckpoint(const std::filesystem::path& path, StateSpaceModel& model,
                    torch::optim::Adam& optimizer, const Progress& progress,
                    const std::string& config_json);

// Restores model, optimiser and torch's default RNG; returns the progress. Throws DataError
// naming the file when it is missing or not a checkpoint.
Progress LoadCheckpoint(const std::filesystem::path& path, StateSpaceModel& model,
                        torch::optim::Adam* optimizer, std::string* config_json = nullptr);

// The resolved training config (JSON text) saved in a checkpoint, without loading the weights:
// the model's shapes come from it. Throws DataError naming the file when it is missing or not
// a checkpoint.
std::string ReadCheckpointConfig(const std::filesystem::path& path);

// A run folder's checkpoint file: <run_dir>/checkpoints/checkpoint.pt.
std::filesystem::path CheckpointPath(const std::filesystem::path& run_dir);

}  // namespace lslam::train
