// Export of the trained posterior as a TorchScript filter (model.pt), built from C++: the
// weights become parameters of a torch::jit::Module whose methods are compiled from TorchScript
// source. Loads with torch::jit::load and with Python's torch.jit.load. Methods:
//   initial_state() -> (s, h, c)                         zeros, [1, latent], [1, hidden] x 2
//   preprocess(rgb: uint8 [H, W, 3]) -> [1, 3, S, S]      area resize, /255, (x - mean) / std
//   step(frame [B,3,S,S], prev_action [B,A], state) -> (mean, std, state)
// `step` runs the prior's LSTM on (s_{t-1}, a_{t-1}), then the posterior; the returned state
// carries the posterior mean as s_t (the deterministic filter used onboard). Metadata is the
// extra file "metadata.json" (lib/latentslam/io/model_metadata.h, docs/model-format.md), which
// also states the preprocessing contract `preprocess` follows.
#pragma once

#include <torch/script.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "latentslam/io/model_metadata.h"
#include "latentslam/train/networks.h"

namespace lslam::train {

// `metadata` gets the model's shapes and normalisation (format, version, image, latent,
// recurrent and action sizes, normalisation) set from the model; the rest (config, flights,
// step, action names) is written as given. Written atomically.
void ExportPosterior(StateSpaceModel& model, ModelMetadata metadata, const std::filesystem::path& out);

// The metadata of a model trained with `config` for `step` steps: the resolved config, its
// flights, and the action names of its first flight with commands (DefaultActionNames() when
// none has, or that file cannot be read any more, e.g. a checkpoint exported elsewhere).
ModelMetadata ExportMetadata(const TrainConfig& config, int64_t step);

// Exports a checkpoint (a run folder or a .pt checkpoint file) to `out` as model.pt. Throws
// DataError naming the file when it is not a checkpoint or fails its checksum (checkpoint.h):
// damaged weights are never exported. Given an exported model.pt instead, it writes the same
// module and metadata with today's checksum (over the weights and the metadata) after verifying
// the one it has: the full checksum, or the weights-only one of models exported before the
// checksum covered the metadata; a damaged model is refused. A model with no checksum at all
// (exported before checksums) is stamped as it is: only for files known to be good.
void ExportCheckpoint(const std::filesystem::path& checkpoint_or_run, const std::filesystem::path& out);

// Writes the exported model at `model` to `out` with `calibration` in its metadata (replacing
// any it had) and today's checksum, after verifying its own; a damaged model is refused.
void ExportWithCalibration(const std::filesystem::path& model, const ModelCalibration& calibration,
                           const std::filesystem::path& out);

// The exported module's parameters by name (lstm_*, conv<i>_w/_b, features_*, head_*): views of
// the model's own tensors (the prior's recurrent cell and the posterior), in export order.
std::vector<std::pair<std::string, torch::Tensor>> PosteriorParameters(StateSpaceModel& model);

// An exported model.pt and its metadata.json, loaded and verified against its checksum. Throws
// DataError naming the file when it is not a TorchScript model, its metadata is not a JSON
// object, or the checksum does not match.
struct VerifiedModel {
  torch::jit::Module module;
  nlohmann::json metadata;
};
VerifiedModel LoadVerifiedModel(const std::filesystem::path& model);

// The TorchScript source of the exported methods, for the given shapes.
std::string PosteriorScriptSource(const ModelOptions& m);

}  // namespace lslam::train
