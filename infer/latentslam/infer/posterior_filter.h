// The exported posterior (model.pt from lslam-train) run onboard as a filter: each frame it
// takes the previous state and command and the new frame, and its mean is the frame's place
// descriptor. Loads the TorchScript archive, checks its metadata, and preallocates its inputs.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "latentslam/slam/descriptor_provider.h"

namespace lslam::infer {

// How a step runs: oneDNN primitives built from the archive's weights (native_posterior.h,
// checked against libtorch at load; kNativeBf16 with the encoder in bf16), or the archive's
// TorchScript code through libtorch.
enum class PosteriorBackend { kNative, kNativeBf16, kLibtorch };

struct ModelInfo {
  std::string path;
  std::string backend;  // "native", "native_bf16" or "libtorch": what Encode runs
  int image_size = 0;
  int latent_size = 0;
  int action_size = 0;
  std::vector<std::string> action_names;
  nlohmann::json metadata;  // the archive's metadata.json (lib/latentslam/io/model_metadata.h)
};

// The model that ships with latentslam (data/models/lab/model.pt): installed under
// share/latentslam/models beside the executable, else in the source tree.
std::string DefaultModelPath();

class PosteriorFilter : public DescriptorProvider {
 public:
  // Throws DataError naming the file when it is not a TorchScript archive, lacks the metadata
  // or the filter methods, or its metadata disagrees with what the model computes.
  // kNative falls back to libtorch, with a warning, when the archive's parameters are not the
  // posterior native_posterior.h implements or its step disagrees with libtorch's by more than
  // fp32 rounding explains (native_step_check.h); kNativeBf16 the same with bf16's rounding, and
  // to the fp32 native step where the CPU has no bf16 kernels.
  explicit PosteriorFilter(const std::string& model_path, PosteriorBackend backend = PosteriorBackend::kNative);
  ~PosteriorFilter() override;

  // Throws DataError when the frames' source gives other actions than the model was trained
  // on: another number of them, or other names (in another order).
  void CheckActions(const std::vector<std::string>& action_names, const std::string& source) const;

  int size() const override;
  const float* Encode(const FrameView& frame) override;  // runs one filter step
  const float* uncertainty() const override;             // the last step's posterior std
  std::string name() const override { return info().path; }
  // The model's input for a frame (what Encode feeds the model): 3 x S x S floats, channel-major,
  // valid until the next Preprocess or Encode. Does not step the filter.
  const float* Preprocess(const FrameView& frame);
  void Reset();  // back to the initial state
  const ModelInfo& info() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lslam::infer
