// A small model (32 x 32 input, 8-d latent) for the libtorch tests: fast, same structure.
#pragma once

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

}  // namespace lslam::testing
