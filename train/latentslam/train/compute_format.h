// How a training step computes: the convolutions' memory layout (train.memory_format) and the
// forward pass's precision (train.precision). Neither changes what is computed, only how fast
// and, for bfloat16, how exactly (docs/training.md "Speed").
#pragma once

#include <string>

#include <ATen/core/ScalarType.h>

#include "latentslam/train/networks.h"
#include "latentslam/train/train_config.h"

namespace lslam::train {

// kChannelsLast stores every convolution weight NHWC, so oneDNN runs the convolutions (and
// their gradients) in its native layout instead of reordering NCHW tensors on every call;
// kContiguous keeps NCHW. Applied after a checkpoint is loaded: it keeps the parameters'
// identity, so an optimiser built on them stays valid.
void ApplyMemoryFormat(StateSpaceModel& model, ConvLayout layout);

// While alive with kBf16, the forward pass runs under libtorch's CPU autocast: convolutions,
// linear layers and the LSTM cell in bfloat16, everything else (the Gaussians, the free energy)
// in float32. kFp32 does nothing. For a training step's forward only: the backward pass follows
// the forward's types, and validation and export stay float32.
class PrecisionScope {
 public:
  explicit PrecisionScope(ForwardPrecision precision);
  ~PrecisionScope();
  PrecisionScope(const PrecisionScope&) = delete;
  PrecisionScope& operator=(const PrecisionScope&) = delete;

 private:
  bool enabled_ = false;
  bool was_enabled_ = false;
  at::ScalarType was_dtype_ = at::kBFloat16;
};

}  // namespace lslam::train
