// The PNGs a training run ends with: the loss curves, and frames vs reconstructions vs the
// prior's open-loop predictions.
#pragma once

#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <vector>

#include "latentslam/train/train_config.h"

namespace lslam::train {

// Two panels, KL and NLL, each with the training rows of metrics.jsonl (step, kl, nll) and the
// validation rows (step, val_kl, val_nll).
void WriteLossCurves(const std::filesystem::path& png, const std::vector<nlohmann::json>& metrics_rows);

// One block per sequence: a row of frames, a row of reconstructions, a row of open-loop
// predictions (the first `observed` steps filtered, the rest imagined). Tensors [B, L, 3, S, S]
// in the model's normalised pixel space.
void WriteReconstructions(const std::filesystem::path& png, const torch::Tensor& frames,
                          const torch::Tensor& reconstructions, const torch::Tensor& predictions, int observed,
                          const ModelOptions& model);

}  // namespace lslam::train
