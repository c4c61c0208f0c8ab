// Export of the trained posterior as a TorchScript filter (model.pt), built from C++: the
// weights become parameters of a torch::jit::Module whose methods are compiled from TorchScript
// source. Loads with torch::jit::load and with Python's torch.jit.load. Methods:
//   initial_state() -> (s, h, c)                         zeros, [1, latent], [1, hidden] x 2
//   preprocess(rgb: uint8 [H, W, 3]) -> [1, 3, S, S]      area resize, /255, (x - mean) / std
//   step(frame [B,3,S,S], prev_action [B,A], state) -> (mean, std, state)
// `step` runs the prior's LSTM on (s_{t-1}, a_{t-1}), then the posterior; the returned state
// carries the posterior mean as s_t (the deterministic filter used onboard). Metadata is the
// extra file "metadata.json" (see docs/model-format.md).
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "latentslam/train/networks.h"

namespace lslam::train {

// `metadata` gets the model's shapes and normalisation added; it should already hold the
// resolved training config ("config") and the flights used ("flights"). Written atomically.
void ExportPosterior(StateSpaceModel& model, nlohmann::json metadata,
                     const std::filesystem::path& out);

// The TorchScript source of the exported methods, for the given shapes.
std::string PosteriorScriptSource(const ModelOptions& m);

}  // namespace lslam::train
