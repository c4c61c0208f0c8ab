// metadata.json, the extra file inside an exported model.pt (docs/model-format.md): format
// "lslam-posterior", version 1. Written by lslam-train's export (train/latentslam/train/export.h),
// read by the onboard filter (infer/latentslam/infer/posterior_filter.h). No libtorch here.
//
// The image preprocessing contract, the one definition the three implementations follow
// (the trainer's PreprocessFrames, the exported module's TorchScript `preprocess`, and the
// filter's preallocated in-place path; PosteriorFilterTest.PreprocessingIsOneContract checks
// they agree to 1e-5):
//   input   uint8 RGB, H x W x 3, row-major (channels "RGB")
//   resize  to image_size x image_size by area averaging, torch's adaptive_avg_pool2d (resize
//           "adaptive_avg_pool2d"; a frame already S x S is left as it is)
//   scale   x * scale, scale = 1/255, to [0, 1]
//   norm    (x - mean) / std
//   output  float [1, 3, S, S] (layout "NCHW")
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lslam {

inline constexpr const char* kModelFormatName = "lslam-posterior";
inline constexpr int kModelFormatVersion = 1;
// Bounds on the sizes a model may declare, checked before anything is allocated for it.
inline constexpr int kMaxModelSide = 1024;    // image_size
inline constexpr int kMaxModelWidth = 16384;  // latent_size, recurrent_size
inline constexpr int kMaxModelActions = 64;   // action_size

// The "normalisation" object: how a frame becomes the model's input (the contract above).
struct ImageNormalisation {
  double scale = 1.0 / 255.0;
  double mean = 0.5;
  double std = 0.25;
  std::string resize = "adaptive_avg_pool2d";
  std::string channels = "RGB";
  std::string layout = "NCHW";
};

// The latent view cells' match threshold and uncertainty limit chosen for this model on tuning
// recordings (lslam-train calibrate; the rule: lib/latentslam/eval/view_cell_calibration.h).
// lslam-run and lslam-ros use them where the config does not set its own.
struct ModelCalibration {
  double latent_threshold = 0;                         // view_cells.latent_threshold, in [0, 2]
  double latent_max_uncertainty = 0;                   // view_cells.latent_max_uncertainty, > 0
  nlohmann::json evidence = nlohmann::json::object();  // the rule, the recordings, what it measured
};

struct ModelMetadata {
  std::string format = kModelFormatName;
  int version = kModelFormatVersion;
  int image_size = 0;                     // S, the square input side
  int latent_size = 0;                    // s
  int recurrent_size = 0;                 // h and c of the prior's LSTM
  int action_size = 0;                    // a
  std::vector<std::string> action_names;  // the action columns, in order
  ImageNormalisation normalisation;
  nlohmann::json config = nlohmann::json::object();  // the resolved training config
  std::vector<std::string> flights;                  // the flight files it was trained on
  int64_t step = 0;                                  // optimiser steps trained
  // FNV-1a 64 of the parameters and buffers and of the rest of this metadata
  // (infer/latentslam/infer/weights_checksum.h), as 16 hex digits: the filter recomputes it on
  // load, so that a damaged archive (weights or metadata) is refused.
  std::string weights_checksum;
  std::optional<ModelCalibration> calibration;  // "calibration", absent in uncalibrated models

  // Throws DataError "<file>: metadata.json: <field>: <problem>" when a field is missing, of
  // the wrong type or out of its range, the format is not "lslam-posterior", the version is not
  // 1, the action names do not match action_size, or the normalisation is not the contract above.
  static ModelMetadata FromJson(const nlohmann::json& j, const std::string& file);
};

nlohmann::json ToJson(const ModelMetadata& m);

// The metadata as the model's checksum covers it: every key except "weights_checksum", as compact
// JSON with the keys sorted (nlohmann's dump(); Python: json.dumps(m, sort_keys=True,
// separators=(",", ":"), ensure_ascii=False)). The same text for the same values, however the
// file was formatted.
std::string CanonicalMetadataText(const nlohmann::json& metadata);

// Parses the text of metadata.json; DataError naming `file` when it is not JSON.
ModelMetadata ParseModelMetadata(const std::string& text, const std::string& file);

}  // namespace lslam
