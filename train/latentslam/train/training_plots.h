// The PNGs a training run ends with: the loss curves, and frames vs reconstructions vs the
// prior's open-loop predictions.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <vector>

#include "latentslam/train/train_config.h"

namespace lslam::train {

struct CurvePoint {
  double step, value;
};

// Training free energy (per logged step) and validation free energy (per epoch), log-scaled y.
void WriteLossCurves(const std::filesystem::path& png, const std::vector<CurvePoint>& train,
                     const std::vector<CurvePoint>& validation);

// One block per sequence: a row of frames, a row of reconstructions, a row of open-loop
// predictions (the first `observed` steps filtered, the rest imagined). Tensors [B, L, 3, S, S]
// in the model's normalised pixel space.
void WriteReconstructions(const std::filesystem::path& png, const torch::Tensor& frames,
                          const torch::Tensor& reconstructions, const torch::Tensor& predictions,
                          int observed, const ModelOptions& model);

}  // namespace lslam::train
