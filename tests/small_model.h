// A small model (32 x 32 input, 8-d latent) for the libtorch tests: fast, same structure.
#pragma once

#include <torch/torch.h>

#include <cstdlib>

#include "latentslam/train/train_config.h"

namespace lslam::testing {

inline train::ModelOptions SmallModel() {
  train::ModelOptions m;
  m.image_size = 32;
  m.latent_size = 8;
  m.encoder_channels = {8, 16, 16, 32};
  m.decoder_channels = {16, 16, 8};
  m.encoder_hidden = 24;
  m.prior_hidden = 20;
  return m;
}

// False only where oneDNN's kernels are limited below AVX-512 (DNNL_MAX_CPU_ISA or
// ONEDNN_MAX_CPU_ISA: tools/test.sh's AVX2 pass) on a CPU with AVX-512, where libtorch still sends
// bf16 convolutions to oneDNN and oneDNN has no kernel for them ("could not create a primitive
// descriptor"). No real CPU is such a pair (without AVX-512 libtorch does not send them to
// oneDNN), so the bf16 tests skip there, saying so; anywhere else a failing bf16 convolution fails them.
inline bool Bf16ConvolutionRuns() {
  if (std::getenv("DNNL_MAX_CPU_ISA") == nullptr && std::getenv("ONEDNN_MAX_CPU_ISA") == nullptr) return true;
  try {
    torch::conv2d(torch::ones({1, 3, 8, 8}, torch::kBFloat16), torch::ones({4, 3, 3, 3}, torch::kBFloat16));
    return true;
  } catch (const std::exception&) {  // oneDNN's own error, through libtorch's ideep
    return false;
  }
}

}  // namespace lslam::testing
