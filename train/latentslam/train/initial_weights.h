// Fine-tuning: a training that starts from the weights of an earlier one (train.init) instead
// of from random ones. The optimiser, the schedule and the progress start afresh.
#pragma once

#include <filesystem>

#include "latentslam/train/networks.h"

namespace lslam::train {

// Sets `model`'s weights from `source`:
//  - a training run folder: all three networks, from its checkpoint (checkpoints/checkpoint.pt);
//  - an exported model.pt: the posterior and the prior's recurrent cell (what the export holds);
//    the prior's head and the likelihood keep their fresh initialisation.
// The source's model config must equal `options` (the shapes, the normalisation, the leaky slope
// and min_std the weights were trained with). Throws ConfigError naming train.init, the source
// and the first model key that differs, and DataError naming the file when the source is
// neither, fails its checksum or lacks a parameter. Torch's default RNG is left as it was.
void InitialiseWeights(const std::filesystem::path& source, const ModelOptions& options, StateSpaceModel& model);

}  // namespace lslam::train
